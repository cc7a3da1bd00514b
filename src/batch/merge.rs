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

use super::journal::{self, Reading};
use super::result::{SweepResult, json_difference};
use super::shard::Shard;
use super::stats::RunKey;
use super::stats::RunRow;
use crate::batch::{BatchError, Refusal};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A file given to `merge`, as read by [`read_file`].
#[derive(Debug, Clone, PartialEq)]
pub enum ShardFile {
    /// A shard's result, as `sweep --out` or `--json` writes it: every run
    /// of its shard.
    Result(SweepResult),
    /// A shard's rows file (`r.rows.jsonl`), read as a result: the runs it
    /// finished, which are fewer than the shard's when it was killed and
    /// not resumed.
    Rows(SweepResult),
    /// A sweep's status file (`r.status.json`): no runs, so it is skipped.
    Status,
}

/// Reads one shard result (`sweep --out` or `--json`).
pub fn read(path: &Path) -> Result<SweepResult, BatchError> {
    parse_result(path, &read_text(path)?)
}

fn read_text(path: &Path) -> Result<String, BatchError> {
    std::fs::read_to_string(path)
        .map_err(|e| BatchError::file(path, "", format!("cannot read: {e}")))
}

fn parse_result(path: &Path, text: &str) -> Result<SweepResult, BatchError> {
    serde_json::from_str(text).map_err(|e| BatchError::Refused {
        file: path.to_path_buf(),
        field: String::new(),
        problem: Refusal::NotAResult {
            reason: e.to_string(),
        },
    })
}

/// Reads a file given to `merge`: a shard's result, its rows file, or a
/// status file written beside them (so that a glob over a sweep's folder
/// can be merged). Anything else is an error naming the file.
pub fn read_file(path: &Path) -> Result<ShardFile, BatchError> {
    if let Reading::Rows(kept) = journal::read(path)? {
        let header = kept.header;
        let scene = header.sweep.scene.clone();
        return Ok(ShardFile::Rows(SweepResult::new(
            header.sweep,
            header.shard,
            scene,
            kept.rows,
        )));
    }
    let text = read_text(path)?;
    match parse_result(path, &text) {
        Ok(result) => Ok(ShardFile::Result(result)),
        Err(_) if serde_json::from_str::<journal::Status>(&text).is_ok() => Ok(ShardFile::Status),
        Err(e) => Err(e),
    }
}

/// Merges shard results (each with the file it came from, for errors).
/// A set with shards missing is refused, naming them, unless
/// `allow_partial`: then the result holds the shards given and names the
/// missing ones in [`SweepResult::missing_shards`].
pub fn merge(
    parts: Vec<(PathBuf, SweepResult)>,
    allow_partial: bool,
) -> Result<SweepResult, BatchError> {
    let files = parts
        .into_iter()
        .map(|(path, result)| (path, ShardFile::Result(result)))
        .collect();
    merge_files(files, allow_partial).map(|merged| merged.result)
}

/// What [`merge_files`] made of its files.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// The merged sweep.
    pub result: SweepResult,
    /// Files passed over, each with why (see [`Selected::skipped`]).
    pub skipped: Vec<(PathBuf, String)>,
}

/// The files given to `merge` that take part, and those passed over.
#[derive(Debug, Clone, PartialEq)]
pub struct Selected {
    /// Each result with its file, and whether it is a rows file (which may
    /// hold fewer runs than its shard).
    pub parts: Vec<(PathBuf, SweepResult, bool)>,
    /// Files passed over, each with why: a status file; a rows file whose
    /// shard is also given as a result.
    pub skipped: Vec<(PathBuf, String)>,
}

/// Sorts the files given to `merge` into those that take part and those
/// passed over: status files are skipped; a rows file counts as its
/// shard's result, unless that shard's result is given too.
#[must_use]
pub fn select(files: Vec<(PathBuf, ShardFile)>) -> Selected {
    let mut skipped = Vec::new();
    let key = |shard: Option<Shard>| shard.map(|s| (s.index, s.count));
    let whole: BTreeMap<Option<(usize, usize)>, PathBuf> = files
        .iter()
        .filter_map(|(path, file)| match file {
            ShardFile::Result(r) => Some((key(r.shard), path.clone())),
            _ => None,
        })
        .collect();
    let mut parts = Vec::new();
    for (path, file) in files {
        match file {
            ShardFile::Status => {
                skipped.push((path, "a sweep's status file, which holds no runs".into()));
            }
            ShardFile::Rows(r) if whole.contains_key(&key(r.shard)) => {
                let why = format!(
                    "the rows of {}, which {} holds whole",
                    shard_name(r.shard),
                    whole[&key(r.shard)].display()
                );
                skipped.push((path, why));
            }
            ShardFile::Rows(r) => parts.push((path, r, true)),
            ShardFile::Result(r) => parts.push((path, r, false)),
        }
    }
    Selected { parts, skipped }
}

/// Merges the files given to `merge`, as [`merge`] does, after
/// [`select`]: the rows file of a shard that did not finish is refused,
/// naming how many runs it holds, unless `allow_partial`: then its runs
/// are merged and the others named in [`SweepResult::missing_runs`].
pub fn merge_files(
    files: Vec<(PathBuf, ShardFile)>,
    allow_partial: bool,
) -> Result<Merged, BatchError> {
    let Selected { parts, skipped } = select(files);
    let result = merge_selected(parts, allow_partial)?;
    Ok(Merged { result, skipped })
}

fn shard_name(shard: Option<Shard>) -> String {
    shard.map_or("the whole sweep".into(), |s| format!("shard {s}"))
}

/// The merge itself, of [`Selected::parts`].
pub fn merge_selected(
    parts: Vec<(PathBuf, SweepResult, bool)>,
    allow_partial: bool,
) -> Result<SweepResult, BatchError> {
    let Some((first_path, first, _)) = parts.first() else {
        return Err(BatchError::Merge("no shard results given".into()));
    };
    let spec = first.sweep.clone();
    let count = first.shard.map_or(1, |s| s.count);
    let mut seen: BTreeMap<usize, &Path> = BTreeMap::new();
    let mut missing_runs = Vec::new();
    for (path, part, from_rows) in &parts {
        if part.sweep != spec {
            let json = |s| serde_json::to_value(s).unwrap_or_default();
            let (field, mine, theirs) =
                json_difference("sweep", &json(&part.sweep), &json(&spec)).unwrap_or_default();
            return Err(BatchError::file(
                path,
                &field,
                format!(
                    "{mine}, but {} has {theirs}: not shards of the same sweep",
                    first_path.display()
                ),
            ));
        }
        let shard = part.shard.unwrap_or(super::shard::Shard::WHOLE);
        if shard.count != count {
            return Err(BatchError::file(
                path,
                "shard",
                format!(
                    "is {shard}, but {} is one of {count} shards",
                    first_path.display()
                ),
            ));
        }
        if let Some(other) = seen.insert(shard.index, path) {
            return Err(BatchError::file(
                path,
                "shard",
                format!(
                    "is {shard}, and so is {}: the shards overlap",
                    other.display()
                ),
            ));
        }
        if let Some(row) = part.rows.iter().find(|r| !shard.owns(r.layout)) {
            return Err(BatchError::file(
                path,
                "rows",
                format!("layout {} does not belong to shard {shard}", row.layout),
            ));
        }
        if *from_rows {
            let have: BTreeSet<RunKey> = part.rows.iter().map(RunRow::key).collect();
            let lacking: Vec<RunKey> = (0..spec.layouts)
                .filter(|&i| shard.owns(i))
                .flat_map(|layout| {
                    spec.planners.iter().map(move |planner| RunKey {
                        layout,
                        planner: planner.clone(),
                    })
                })
                .filter(|k| !have.contains(k))
                .collect();
            if !lacking.is_empty() && !allow_partial {
                return Err(BatchError::Refused {
                    file: path.to_path_buf(),
                    field: "rows".into(),
                    problem: Refusal::ShardUnfinished {
                        have: have.len(),
                        total: have.len() + lacking.len(),
                        shard: shard_name(part.shard),
                    },
                });
            }
            missing_runs.extend(lacking);
        }
    }
    let missing: Vec<Shard> = (1..=count)
        .filter(|k| !seen.contains_key(k))
        .map(|index| Shard { index, count })
        .collect();
    if !missing.is_empty() && !allow_partial {
        let names: Vec<String> = missing.iter().map(Shard::to_string).collect();
        return Err(BatchError::MergeRefused(Refusal::MissingShards(
            names.join(", "),
        )));
    }
    let scene_file = first.scene_file.clone();
    let mut runs: BTreeMap<_, &Path> = BTreeMap::new();
    for (path, part, _) in &parts {
        for r in &part.rows {
            if let Some(other) = runs.insert((r.layout, r.planner.clone()), path) {
                return Err(BatchError::file(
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
    let expected = layouts * spec.planners.len() - missing_runs.len();
    if runs.len() != expected {
        return Err(BatchError::Merge(format!(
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
    let rows: Vec<_> = parts.into_iter().flat_map(|(_, p, _)| p.rows).collect();
    let mut merged = SweepResult::new(spec, None, scene_file, rows);
    merged.missing_shards = missing;
    missing_runs.sort();
    merged.missing_runs = missing_runs;
    Ok(merged)
}
