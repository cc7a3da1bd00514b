//! Which shard of a sweep this process runs, from the flags and the
//! environment; first match wins:
//! 1. `--shard K/N`;
//! 2. `JOB_COMPLETION_INDEX` (Kubernetes Indexed Jobs, counted from 0), with
//!    N from `--shards N` or `ARMTWIN_SHARDS` (Kubernetes does not export
//!    the completion count);
//! 3. `SLURM_ARRAY_TASK_ID` (Slurm job arrays), counted from
//!    `SLURM_ARRAY_TASK_MIN` (default 0), with N from `--shards N` or
//!    `SLURM_ARRAY_TASK_COUNT`;
//! 4. otherwise the whole sweep (`1/1`). `--shard 1/1` ignores the
//!    environment, for a full sweep inside a batch job.
//!
//! Which layouts a shard runs is the library's [`Shard`].

use super::CommandError;
use armtwin::batch::shard::Shard;

/// The shard to run and where it came from (for the log line), from the
/// flags and the environment as [the module](self) describes. `env` looks
/// up a variable (`std::env::var` in the binary, a map in tests).
pub fn resolve(
    flag: Option<Shard>,
    shards: Option<usize>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<(Shard, &'static str), CommandError> {
    if let Some(shard) = flag {
        if shards.is_some() {
            return Err(CommandError::flag(
                "--shards",
                "conflicts with --shard K/N, which already gives the count",
            ));
        }
        return Ok((shard, "--shard"));
    }
    let number = |var: &'static str| -> Result<Option<u64>, CommandError> {
        match env(var) {
            None => Ok(None),
            Some(v) => v.trim().parse::<u64>().map(Some).map_err(|_| {
                CommandError::flag(var, format!("expected a non-negative integer, got {v:?}"))
            }),
        }
    };
    let count = |fallback: &'static str, index_var: &'static str| -> Result<u64, CommandError> {
        if let Some(n) = shards {
            return Ok(n as u64);
        }
        number(fallback)?.ok_or_else(|| {
            CommandError::flag(
                index_var,
                format!(
                    "is set, but the shard count is unknown: give --shards N or set {fallback}"
                ),
            )
        })
    };
    if let Some(index) = number("JOB_COMPLETION_INDEX")? {
        let n = count("ARMTWIN_SHARDS", "JOB_COMPLETION_INDEX")?;
        let shard =
            Shard::new(index, n).map_err(|e| CommandError::flag("JOB_COMPLETION_INDEX", e))?;
        return Ok((shard, "JOB_COMPLETION_INDEX"));
    }
    if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let n = count("SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID")?;
        let index = id.checked_sub(min).ok_or_else(|| {
            CommandError::flag(
                "SLURM_ARRAY_TASK_ID",
                format!("{id} is below SLURM_ARRAY_TASK_MIN {min}"),
            )
        })?;
        let shard =
            Shard::new(index, n).map_err(|e| CommandError::flag("SLURM_ARRAY_TASK_ID", e))?;
        return Ok((shard, "SLURM_ARRAY_TASK_ID"));
    }
    if shards.is_some() {
        return Err(CommandError::flag(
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
