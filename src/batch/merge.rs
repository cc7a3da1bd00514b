//! `armtwin merge`: shard results back into one sweep.
//!
//! The merged result is built exactly as an unsharded sweep builds its
//! own: the shards' rows, sorted, and statistics recomputed from them (a
//! shard's own statistics are ignored; percentiles do not add up). So a
//! merge of all shards equals the unsharded sweep number for number,
//! except the wall-clock fields (`plan_time_s`, `wall_time_s`), which no
//! two executions share. Before merging it checks that the shards belong
//! together: the same sweep (scene and its content, seed, layout count,
//! planners, sensor, box parameters, version), each shard exactly once,
//! none missing (unless a partial merge is asked for), and every (layout,
//! planner) run exactly once.

use super::result::{SweepResult, SweepSpec};
use super::shard::Shard;
use crate::error::Error;
use crate::scene::{FieldError, SceneError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Reads one shard result.
pub fn read(path: &Path) -> Result<SweepResult, Error> {
    let text =
        std::fs::read_to_string(path).map_err(|e| input(path, "", format!("cannot read: {e}")))?;
    serde_json::from_str(&text).map_err(|e| {
        input(
            path,
            "",
            format!("not a sweep result (`armtwin sweep --json` or --out): {e}"),
        )
    })
}

fn input(path: &Path, field: &str, message: String) -> Error {
    Error::Input(SceneError::new(path, FieldError::new(field, message)))
}

/// Merges shard results (each with the file it came from, for errors).
/// A set with shards missing is refused, naming them, unless
/// `allow_partial`: then the result holds the shards given and names the
/// missing ones in [`SweepResult::missing_shards`].
pub fn merge(
    parts: Vec<(PathBuf, SweepResult)>,
    allow_partial: bool,
) -> Result<SweepResult, Error> {
    let Some((first_path, first)) = parts.first() else {
        return Err(Error::Merge("no shard results given".into()));
    };
    let spec = first.sweep.clone();
    let count = first.shard.map_or(1, |s| s.count);
    let mut seen: BTreeMap<usize, &Path> = BTreeMap::new();
    for (path, part) in &parts {
        if part.sweep != spec {
            let (field, mine, theirs) = difference(&part.sweep, &spec);
            return Err(input(
                path,
                &format!("sweep.{field}"),
                format!(
                    "{mine}, but {} has {theirs}: not shards of the same sweep",
                    first_path.display()
                ),
            ));
        }
        let shard = part.shard.unwrap_or(super::shard::Shard::WHOLE);
        if shard.count != count {
            return Err(input(
                path,
                "shard",
                format!(
                    "is {shard}, but {} is one of {count} shards",
                    first_path.display()
                ),
            ));
        }
        if let Some(other) = seen.insert(shard.index, path) {
            return Err(input(
                path,
                "shard",
                format!(
                    "is {shard}, and so is {}: the shards overlap",
                    other.display()
                ),
            ));
        }
        if let Some(row) = part.rows.iter().find(|r| !shard.owns(r.layout)) {
            return Err(input(
                path,
                "rows",
                format!("layout {} does not belong to shard {shard}", row.layout),
            ));
        }
    }
    let missing: Vec<Shard> = (1..=count)
        .filter(|k| !seen.contains_key(k))
        .map(|index| Shard { index, count })
        .collect();
    if !missing.is_empty() && !allow_partial {
        let names: Vec<String> = missing.iter().map(Shard::to_string).collect();
        return Err(Error::Merge(format!(
            "missing shard {}: a merge needs every shard (or --allow-partial, to merge those given)",
            names.join(", ")
        )));
    }
    let scene_file = first.scene_file.clone();
    let mut runs: BTreeMap<_, &Path> = BTreeMap::new();
    for (path, part) in &parts {
        for r in &part.rows {
            if let Some(other) = runs.insert((r.layout, r.planner.clone()), path) {
                return Err(input(
                    path,
                    "rows",
                    format!(
                        "layout {} with {} is in {} too: the shards overlap",
                        r.layout,
                        r.planner,
                        other.display()
                    ),
                ));
            }
        }
    }
    let held = |shard: &Shard| (0..spec.layouts).filter(|&i| shard.owns(i)).count();
    let layouts: usize = seen
        .keys()
        .map(|&index| held(&Shard { index, count }))
        .sum();
    let expected = layouts * spec.planners.len();
    if runs.len() != expected {
        return Err(Error::Merge(format!(
            "the shards hold {} runs, but {} has {expected} ({layouts} layouts x {} planners)",
            runs.len(),
            if missing.is_empty() {
                "the sweep".to_string()
            } else {
                "the shards given".to_string()
            },
            spec.planners.len()
        )));
    }
    let rows: Vec<_> = parts.into_iter().flat_map(|(_, p)| p.rows).collect();
    let mut merged = SweepResult::new(spec, None, scene_file, rows);
    merged.missing_shards = missing;
    Ok(merged)
}

/// The first field in which two specs differ, with both values.
fn difference(a: &SweepSpec, b: &SweepSpec) -> (String, String, String) {
    let (ja, jb) = (
        serde_json::to_value(a).unwrap_or_default(),
        serde_json::to_value(b).unwrap_or_default(),
    );
    if let (Some(ma), Some(mb)) = (ja.as_object(), jb.as_object()) {
        for (k, va) in ma {
            let vb = mb.get(k).cloned().unwrap_or_default();
            if *va != vb {
                return (k.clone(), va.to_string(), vb.to_string());
            }
        }
    }
    (String::new(), ja.to_string(), jb.to_string())
}
