//! How the command line spells the library's enums. The library types
//! know nothing of clap; their names come from [`PlannerKind::name`] and
//! [`SensorModel::name`] (the same spelling as scene files and reports),
//! and only the `--help` descriptions live here.

use crate::scene::{PlannerKind, SensorModel};
use clap::ValueEnum;
use clap::builder::PossibleValue;

impl ValueEnum for PlannerKind {
    fn value_variants<'a>() -> &'a [Self] {
        &PlannerKind::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        let help = match self {
            PlannerKind::Mpaa => {
                "Multipath Adaptive A*: forward A* that keeps what earlier searches learned \
                 (heuristic and paths), with lazy edge checks"
            }
            PlannerKind::DstarLite => "D* Lite: reuses its search across discoveries",
            PlannerKind::Astar => "A* from scratch at every replan (the source's method)",
            PlannerKind::Seed => "The source's \"up and over\" modification",
        };
        Some(PossibleValue::new(self.name()).help(help))
    }
}

impl ValueEnum for SensorModel {
    fn value_variants<'a>() -> &'a [Self] {
        &SensorModel::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        let help = match self {
            SensorModel::Contact => "The source's: whether the next state would touch an obstacle",
            SensorModel::Proximity => "Surfaces within range, as voxels",
            SensorModel::Object => "A whole box once any of it is within range",
        };
        Some(PossibleValue::new(self.name()).help(help))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Scene files (serde), the command line (clap) and reports (`name`)
    /// spell every planner and sensor the same way.
    #[test]
    fn one_spelling_per_name() {
        for kind in PlannerKind::ALL {
            let name = kind.name();
            assert_eq!(serde_json::to_string(&kind).unwrap(), format!("\"{name}\""));
            assert_eq!(PlannerKind::from_str(name, false), Ok(kind));
        }
        for model in SensorModel::ALL {
            let name = model.name();
            assert_eq!(
                serde_json::to_string(&model).unwrap(),
                format!("\"{name}\"")
            );
            assert_eq!(SensorModel::from_str(name, false), Ok(model));
        }
    }
}
