//! Free-space tables kept on disk, so that a single `run` need not search
//! them again each time.
//!
//! A table is written whole (every state it is exact for, up to its
//! limit), so that a table read back answers every question without a
//! search. Its file is named by a hash of what it depends on (the arm,
//! lattice, table, margin, goal and focus), and its first lines hold the
//! build that wrote it (the version, and the size and modification time
//! of the executable) and that key in full. A table is the output of the
//! oracle's code, so a file of another build is not trusted: it is
//! replaced, which also keeps one file per key however many builds come
//! and go. A file whose build, key or length is not what is expected is
//! ignored (and replaced): it is a cache, never an input.

use super::CostToGo;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The first bytes of every table file, with the format's version.
const MAGIC: &str = "armtwin free-space table 1";

/// Where the table with `key` lives in `dir`: named by the key's hash, a
/// name and not a check (the key inside the file is that).
pub fn path(dir: &Path, key: &str) -> PathBuf {
    dir.join(format!("{:016x}.table", crate::rng::fnv1a(key.as_bytes())))
}

/// The limit and the exact states of the table with `key` that `build`
/// wrote in `dir`, if a whole one is there.
pub fn read(dir: &Path, build: &str, key: &str) -> Option<(f64, Vec<(u32, f64)>)> {
    let bytes = std::fs::read(path(dir, key)).ok()?;
    let head = header(build, key);
    let body = bytes.strip_prefix(head.as_bytes())?;
    let (limit, body) = body.split_first_chunk::<8>()?;
    let (count, body) = body.split_first_chunk::<8>()?;
    let count = u64::from_le_bytes(*count) as usize;
    if body.len() != count.checked_mul(12)? {
        return None;
    }
    let states = body
        .chunks_exact(12)
        .map(|c| {
            let (s, g) = c.split_at(4);
            (
                u32::from_le_bytes(s.try_into().expect("4 bytes")),
                f64::from_le_bytes(g.try_into().expect("8 bytes")),
            )
        })
        .collect();
    Some((f64::from_le_bytes(*limit), states))
}

/// Writes `table` (whole) under `key` in `dir`, as written by `build`:
/// into a temporary file renamed into place, so that a reader never sees
/// half of one.
pub fn write(dir: &Path, build: &str, key: &str, table: &CostToGo) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let (limit, states) = table.exact_states();
    let mut bytes = header(build, key).into_bytes();
    bytes.extend_from_slice(&limit.to_le_bytes());
    bytes.extend_from_slice(&(states.len() as u64).to_le_bytes());
    for (s, g) in states {
        bytes.extend_from_slice(&s.to_le_bytes());
        bytes.extend_from_slice(&g.to_le_bytes());
    }
    let target = path(dir, key);
    let tmp = target.with_extension(format!("tmp{}", std::process::id()));
    let mut file = std::fs::File::create(&tmp)?;
    file.write_all(&bytes)?;
    drop(file);
    std::fs::rename(&tmp, &target).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// The lines before a table's numbers.
fn header(build: &str, key: &str) -> String {
    format!("{MAGIC}\n{build}\n{key}\n")
}

/// The cache folder a user's tools would use: `$XDG_CACHE_HOME/armtwin`,
/// else `~/.cache/armtwin`; none without either variable.
pub fn default_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| {
            std::env::var_os("HOME")
                .filter(|v| !v.is_empty())
                .map(|h| PathBuf::from(h).join(".cache"))
        })?;
    Some(base.join("armtwin").join("free-space"))
}
