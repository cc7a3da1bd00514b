//! Which share of a sweep this process runs.
//!
//! Shard K of N (K counted from 1, like `split -n K/N`) runs the layouts
//! `i` with `i % N == K - 1`: interleaved, so that every shard gets a fair
//! mix of layouts and one of them finishing early says nothing about the
//! rest. Layout `i` always uses seed `S + i`, whatever the sharding, which
//! is what lets `merge` rebuild the unsharded sweep exactly.
//!
//! Where the shard comes from, first match wins:
//! 1. `--shard K/N`;
//! 2. `JOB_COMPLETION_INDEX` (Kubernetes Indexed Jobs, counted from 0), with
//!    N from `--shards N` or `ARMTWIN_SHARDS` (Kubernetes does not export
//!    the completion count);
//! 3. `SLURM_ARRAY_TASK_ID` (Slurm job arrays), counted from
//!    `SLURM_ARRAY_TASK_MIN` (default 0), with N from `--shards N` or
//!    `SLURM_ARRAY_TASK_COUNT`;
//! 4. otherwise the whole sweep (`1/1`). `--shard 1/1` ignores the
//!    environment, for a full sweep inside a batch job.

use crate::error::Error;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Shard `index` (from 1) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, 1 ..= count.
    pub index: usize,
    /// How many shards the sweep is split into.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Whether layout `i` (from 0) belongs to this shard.
    pub fn owns(&self, layout: usize) -> bool {
        layout % self.count == self.index - 1
    }

    /// Whether this is the whole sweep.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }

    fn new(index0: u64, count: u64, what: &str) -> Result<Shard, String> {
        if count == 0 {
            return Err(format!("{what}: the shard count must be at least 1"));
        }
        if index0 >= count {
            return Err(format!(
                "{what}: shard {} is beyond the shard count {count}",
                index0 + 1
            ));
        }
        Ok(Shard {
            index: index0 as usize + 1,
            count: count as usize,
        })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Parses `--shard K/N` (K from 1).
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let bad = || format!("expected K/N with 1 <= K <= N, e.g. 2/8, got {s:?}");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: u64 = k.trim().parse().map_err(|_| bad())?;
    let n: u64 = n.trim().parse().map_err(|_| bad())?;
    if k == 0 || k > n {
        return Err(bad());
    }
    Shard::new(k - 1, n, "--shard")
}

/// The shard to run and where it came from (for the log line), from the
/// flags and the environment as [the module](self) describes. `env` looks
/// up a variable (`std::env::var` in the binary, a map in tests).
pub fn resolve(
    flag: Option<Shard>,
    shards: Option<usize>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<(Shard, &'static str), Error> {
    if let Some(shard) = flag {
        if shards.is_some() {
            return Err(Error::flag(
                "--shards",
                "conflicts with --shard K/N, which already gives the count",
            ));
        }
        return Ok((shard, "--shard"));
    }
    let number = |var: &str| -> Result<Option<u64>, Error> {
        match env(var) {
            None => Ok(None),
            Some(v) => v.trim().parse::<u64>().map(Some).map_err(|_| {
                Error::flag(var, format!("expected a non-negative integer, got {v:?}"))
            }),
        }
    };
    let count = |fallback: &str, index_var: &str| -> Result<u64, Error> {
        if let Some(n) = shards {
            return Ok(n as u64);
        }
        number(fallback)?.ok_or_else(|| {
            Error::flag(
                index_var,
                format!(
                    "is set, but the shard count is unknown: give --shards N or set {fallback}"
                ),
            )
        })
    };
    if let Some(index) = number("JOB_COMPLETION_INDEX")? {
        let n = count("ARMTWIN_SHARDS", "JOB_COMPLETION_INDEX")?;
        let shard = Shard::new(index, n, "JOB_COMPLETION_INDEX")
            .map_err(|e| Error::flag("JOB_COMPLETION_INDEX", e))?;
        return Ok((shard, "JOB_COMPLETION_INDEX"));
    }
    if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let n = count("SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID")?;
        let index = id.checked_sub(min).ok_or_else(|| {
            Error::flag(
                "SLURM_ARRAY_TASK_ID",
                format!("{id} is below SLURM_ARRAY_TASK_MIN {min}"),
            )
        })?;
        let shard = Shard::new(index, n, "SLURM_ARRAY_TASK_ID")
            .map_err(|e| Error::flag("SLURM_ARRAY_TASK_ID", e))?;
        return Ok((shard, "SLURM_ARRAY_TASK_ID"));
    }
    if shards.is_some() {
        return Err(Error::flag(
            "--shards",
            "needs the shard index from JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID; use --shard K/N to give both",
        ));
    }
    Ok((Shard::WHOLE, "default"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env(vars: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let map: HashMap<String, String> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| map.get(k).cloned()
    }

    #[test]
    fn parses_k_of_n() {
        assert_eq!(parse_shard("2/3"), Ok(Shard { index: 2, count: 3 }));
        for bad in ["0/3", "4/3", "1/0", "x", "1/", "-1/2"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_partition_the_layouts() {
        let shards = [1, 2, 3].map(|index| Shard { index, count: 3 });
        for i in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.owns(i)).count(), 1);
        }
    }

    #[test]
    fn precedence_flag_then_kubernetes_then_slurm() {
        let all = env(&[
            ("JOB_COMPLETION_INDEX", "1"),
            ("ARMTWIN_SHARDS", "4"),
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "5"),
        ]);
        let flag = Shard { index: 1, count: 1 };
        assert_eq!(resolve(Some(flag), None, &all).unwrap().0, flag);
        assert_eq!(
            resolve(None, None, &all).unwrap(),
            (Shard { index: 2, count: 4 }, "JOB_COMPLETION_INDEX")
        );
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "5"),
        ]);
        assert_eq!(
            resolve(None, None, &slurm).unwrap().0,
            Shard { index: 3, count: 5 }
        );
        assert_eq!(
            resolve(None, Some(8), &slurm).unwrap().0,
            Shard { index: 3, count: 8 }
        );
        assert_eq!(resolve(None, None, env(&[])).unwrap().0, Shard::WHOLE);
    }

    #[test]
    fn incomplete_environment_is_bad_input() {
        let e = resolve(None, None, env(&[("JOB_COMPLETION_INDEX", "0")])).unwrap_err();
        assert!(e.to_string().starts_with("JOB_COMPLETION_INDEX: "), "{e}");
        assert!(resolve(None, Some(2), env(&[])).is_err());
        assert!(resolve(None, None, env(&[("SLURM_ARRAY_TASK_ID", "x")])).is_err());
        let over = env(&[("JOB_COMPLETION_INDEX", "4"), ("ARMTWIN_SHARDS", "4")]);
        assert!(resolve(None, None, over).is_err());
    }
}
