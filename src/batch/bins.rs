//! `sweep --vary`'s results: runs binned by a varied field, per planner,
//! with the shares placed and collided (the table `sweep` prints and the
//! points `--plot` draws).

use super::result::SweepResult;
use super::vary::{Drawn, Vary};
use crate::planning::PlannerId;

/// Success and collision counts of runs binned by one varied field.
#[derive(Debug, Clone, PartialEq)]
pub struct Bin {
    /// The bin's low end (inclusive).
    pub lo: f64,
    /// The bin's high end (inclusive for the last bin).
    pub hi: f64,
    /// Runs whose drawn value fell in the bin.
    pub runs: usize,
    /// Of them, runs that placed the body.
    pub placed: usize,
    /// Of them, runs with any collision.
    pub collided: usize,
}

/// At most this many bins per field: with a few hundred layouts, a bin
/// still holds some tens of runs.
pub const BINS: usize = 8;

/// The bins of `vary`'s range for the values `(value, placed, collided)`:
/// [`BINS`] equal ones for a float field, one per integer for an integer
/// field with few values, one for a constant.
pub fn bins(vary: &Vary, runs: impl Iterator<Item = (f64, bool, bool)>) -> Vec<Bin> {
    let (lo, hi) = (vary.min.as_f64(), vary.max.as_f64());
    let n = match (vary.min, vary.max) {
        _ if lo == hi => 1,
        (Drawn::Int(a), Drawn::Int(b)) if b - a < BINS as u64 => (b - a + 1) as usize,
        _ => BINS,
    };
    let integers = matches!(vary.min, Drawn::Int(_)) && n > 1 && (hi - lo) as usize + 1 == n;
    let mut out: Vec<Bin> = (0..n)
        .map(|k| {
            let (a, b) = if integers {
                (lo + k as f64, lo + k as f64)
            } else {
                let w = (hi - lo) / n as f64;
                (
                    lo + w * k as f64,
                    if k + 1 == n {
                        hi
                    } else {
                        lo + w * (k + 1) as f64
                    },
                )
            };
            Bin {
                lo: a,
                hi: b,
                runs: 0,
                placed: 0,
                collided: 0,
            }
        })
        .collect();
    for (v, placed, collided) in runs {
        let k = if n == 1 || hi == lo {
            0
        } else {
            (((v - lo) / (hi - lo) * n as f64).floor() as usize).min(n - 1)
        };
        let b = &mut out[k];
        b.runs += 1;
        b.placed += usize::from(placed);
        b.collided += usize::from(collided);
    }
    out
}

/// One varied field's bins for one planner of `result`.
pub fn planner_bins(result: &SweepResult, vary: &Vary, planner: &PlannerId) -> Vec<Bin> {
    let runs = result
        .rows
        .iter()
        .filter(|r| r.planner == *planner)
        .filter_map(|r| {
            let v = r.vary.get(&vary.field)?;
            Some((v.as_f64(), r.reached, r.collisions > 0))
        });
    bins(vary, runs)
}

/// A bin's label: the integer, or `lo..hi` with as many decimals as the
/// bins' width needs to tell them apart.
pub fn label(bin: &Bin) -> String {
    if bin.lo == bin.hi {
        return format!("{}", bin.lo);
    }
    let decimals = (1.0 - (bin.hi - bin.lo).log10().floor()).clamp(0.0, 9.0) as usize;
    format!("{:.*}..{:.*}", decimals, bin.lo, decimals, bin.hi)
}

/// The text table `sweep` prints after its statistics with `--vary`:
/// per varied field, planner and bin, the runs, the share placed and the
/// share with any collision.
pub fn rates_table(result: &SweepResult) -> String {
    let mut out = String::new();
    for vary in &result.sweep.vary {
        let header = [vary.field.as_str(), "planner", "runs", "placed", "collided"];
        let mut rows: Vec<[String; 5]> = Vec::new();
        for planner in &result.sweep.planners {
            for bin in planner_bins(result, vary, planner) {
                let share = |n: usize| {
                    if bin.runs == 0 {
                        "-".to_string()
                    } else {
                        format!("{:.1}%", 100.0 * n as f64 / bin.runs as f64)
                    }
                };
                rows.push([
                    label(&bin),
                    planner.to_string(),
                    bin.runs.to_string(),
                    share(bin.placed),
                    share(bin.collided),
                ]);
            }
        }
        out.push('\n');
        out.push_str(&super::text_table(&header, &rows, 2..5));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::vary::resolve;

    const SEED: &str = include_str!("../../scenes/seed.toml");

    fn scene() -> crate::scene::Scene {
        crate::scene::parse(SEED, "seed").unwrap()
    }

    fn specs(s: &[&str]) -> Vec<crate::batch::vary::VaryRange> {
        s.iter().map(|s| s.parse().unwrap()).collect()
    }

    #[test]
    fn bins_cover_the_range() {
        let vary = resolve(&specs(&["sensor.dropout=0..0.8"]), &scene()).unwrap();
        let b = bins(
            &vary[0],
            [(0.0, true, false), (0.8, false, true), (0.45, true, true)].into_iter(),
        );
        assert_eq!(b.len(), BINS);
        assert_eq!((b[0].runs, b[0].placed), (1, 1));
        assert_eq!((b[BINS - 1].runs, b[BINS - 1].collided), (1, 1));
        assert_eq!(b[4].runs, 1);
        let ints = resolve(&specs(&["sensor.latency_steps=0..2"]), &scene()).unwrap();
        let b = bins(&ints[0], [(2.0, true, false)].into_iter());
        assert_eq!((b.len(), b[2].runs, b[2].lo), (3, 1, 2.0));
    }
}
