//! Which share of a sweep this process runs.
//!
//! Shard K of N (K counted from 1, like `split -n K/N`) runs the layouts
//! `i` with `i % N == K - 1`: interleaved, so that every shard gets a fair
//! mix of layouts and one of them finishing early says nothing about the
//! rest. Layout `i` always uses seed `S + i`, whatever the sharding, which
//! is what lets `merge` rebuild the unsharded sweep exactly.
//!
//! Which shard a process runs (from `--shard K/N`, or a batch system's
//! array index) is the command line's to decide.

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

    /// Shard `index0 + 1` of `count`, if there is such a shard.
    pub fn new(index0: u64, count: u64) -> Result<Shard, ShardError> {
        if count == 0 {
            return Err(ShardError::NoShards);
        }
        if index0 >= count {
            return Err(ShardError::Beyond {
                shard: index0 + 1,
                count,
            });
        }
        Ok(Shard {
            index: index0 as usize + 1,
            count: count as usize,
        })
    }
}

/// Why there is no such shard.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// A sweep split into no shards.
    #[error("the shard count must be at least 1")]
    NoShards,
    /// Not `K/N` with `1 <= K <= N`.
    #[error("expected K/N with 1 <= K <= N, e.g. 2/8, got {0:?}")]
    NotKOfN(String),
    /// A shard past the last one.
    #[error("shard {shard} is beyond the shard count {count}")]
    Beyond {
        /// The shard, from 1.
        shard: u64,
        /// The shard count.
        count: u64,
    },
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = ShardError;

    /// `K/N` with `1 <= K <= N` (K from 1).
    fn from_str(s: &str) -> Result<Self, ShardError> {
        let bad = || ShardError::NotKOfN(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: u64 = k.trim().parse().map_err(|_| bad())?;
        let n: u64 = n.trim().parse().map_err(|_| bad())?;
        if k == 0 || k > n {
            return Err(bad());
        }
        Shard::new(k - 1, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_k_of_n() {
        assert_eq!("2/3".parse(), Ok(Shard { index: 2, count: 3 }));
        for bad in ["0/3", "4/3", "1/0", "x", "1/", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_partition_the_layouts() {
        let shards = [1, 2, 3].map(|index| Shard { index, count: 3 });
        for i in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.owns(i)).count(), 1);
        }
        assert_eq!(
            Shard::new(3, 3),
            Err(ShardError::Beyond { shard: 4, count: 3 })
        );
        assert_eq!(Shard::new(0, 0), Err(ShardError::NoShards));
    }
}
