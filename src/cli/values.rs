//! How the command line spells the library's enums. The library types
//! know nothing of clap; their names come from [`PlannerKind::name`] and
//! [`SensorModel::name`] (the same spelling as scene files and reports),
//! and only the `--help` descriptions live here.

use armtwin::scene::{PlannerKind, SensorModel};
use clap::ValueEnum;
use clap::builder::PossibleValue;

/// A planner as a flag's value (`--planner mpaa`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlannerArg(pub PlannerKind);

/// A sensor model as a flag's value (`--sensor contact`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SensorArg(pub SensorModel);

const PLANNERS: [PlannerArg; 4] = [
    PlannerArg(PlannerKind::Mpaa),
    PlannerArg(PlannerKind::DstarLite),
    PlannerArg(PlannerKind::Astar),
    PlannerArg(PlannerKind::UpAndOver),
];

const SENSORS: [SensorArg; 3] = [
    SensorArg(SensorModel::Contact),
    SensorArg(SensorModel::Proximity),
    SensorArg(SensorModel::Object),
];

impl ValueEnum for PlannerArg {
    fn value_variants<'a>() -> &'a [Self] {
        &PLANNERS
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        let help = match self.0 {
            PlannerKind::Mpaa => {
                "Multipath Adaptive A*: forward A* that keeps what earlier searches learned \
                 (heuristic and paths), with lazy edge checks"
            }
            PlannerKind::DstarLite => "D* Lite: reuses its search across discoveries",
            PlannerKind::Astar => "A* from scratch at every replan (the source's method)",
            PlannerKind::UpAndOver => "The source's \"up and over\" modification",
        };
        Some(PossibleValue::new(self.0.name()).help(help))
    }
}

impl ValueEnum for SensorArg {
    fn value_variants<'a>() -> &'a [Self] {
        &SENSORS
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        let help = match self.0 {
            SensorModel::Contact => "The source's: whether the next state would touch an obstacle",
            SensorModel::Proximity => "Surfaces within range, as voxels",
            SensorModel::Object => "A whole box once any of it is within range",
        };
        Some(PossibleValue::new(self.0.name()).help(help))
    }
}

/// A point `X,Y,Z` in metres (`ik --target`): three finite numbers.
pub fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || format!("expected X,Y,Z in metres (e.g. 0.2,0.1,0.05), got {s:?}");
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut p = [0.0; 3];
    for (dst, part) in p.iter_mut().zip(&parts) {
        *dst = part.parse::<f64>().map_err(|_| bad())?;
        if !dst.is_finite() {
            return Err(bad());
        }
    }
    Ok(p)
}

/// Parses a count that must be positive (`--jobs`, `--shards`): 0 jobs
/// would never finish and 0 shards would hold nothing.
pub fn parse_count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("expected a whole number >= 1, got {s:?}")),
    }
}

/// Parses `--clearance`: a finite distance >= 0.
pub fn parse_clearance(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("expected a distance >= 0 in metres, got {s:?}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scene files (serde), the command line (clap) and reports (`name`)
    /// spell every planner and sensor the same way.
    #[test]
    fn one_spelling_per_name() {
        assert_eq!(PLANNERS.map(|p| p.0), PlannerKind::ALL);
        assert_eq!(SENSORS.map(|s| s.0), SensorModel::ALL);
        for kind in PlannerKind::ALL {
            let name = kind.name();
            assert_eq!(serde_json::to_string(&kind).unwrap(), format!("\"{name}\""));
            assert_eq!(PlannerArg::from_str(name, false), Ok(PlannerArg(kind)));
        }
        for model in SensorModel::ALL {
            let name = model.name();
            assert_eq!(
                serde_json::to_string(&model).unwrap(),
                format!("\"{name}\"")
            );
            assert_eq!(SensorArg::from_str(name, false), Ok(SensorArg(model)));
        }
    }
}
