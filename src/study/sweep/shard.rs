//! A shard of a sweep: the runs whose index is `I` modulo `N`, given as `I/N`.

use std::str::FromStr;

use thiserror::Error;

/// Shard `index` of `count`: the runs `r` with `r % count == index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// I, `< count`
    pub index: usize,
    /// N, `>= 1`
    pub count: usize,
}

/// A shard that cannot be.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum ShardError {
    /// not two whole numbers `I/N`
    #[error("'{0}' is not I/N (two whole numbers, e.g. 0/4)")]
    Malformed(String),
    /// N = 0
    #[error("{index}/0: the number of shards N must be >= 1")]
    NoShards {
        /// I
        index: usize,
    },
    /// I >= N
    #[error("{index}/{count}: the shard I must be < N = {count} (0 to {})", count - 1)]
    OutOfRange {
        /// I
        index: usize,
        /// N
        count: usize,
    },
}

impl Shard {
    /// The whole sweep: shard 0 of 1.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Self, ShardError> {
        if count == 0 {
            Err(ShardError::NoShards { index })
        } else if index >= count {
            Err(ShardError::OutOfRange { index, count })
        } else {
            Ok(Shard { index, count })
        }
    }

    /// Whether run `run` is in this shard.
    pub fn holds(&self, run: usize) -> bool {
        run % self.count == self.index
    }

    /// Whether this shard is the whole sweep.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    fn from_str(s: &str) -> Result<Self, ShardError> {
        let malformed = || ShardError::Malformed(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(malformed)?;
        let whole = |t: &str| t.trim().parse::<usize>().map_err(|_| malformed());
        Shard::new(whole(i)?, whole(n)?)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition_the_runs() {
        assert_eq!("1/3".parse(), Ok(Shard { index: 1, count: 3 }));
        assert_eq!(
            "3/3".parse::<Shard>(),
            Err(ShardError::OutOfRange { index: 3, count: 3 })
        );
        assert_eq!("0/0".parse::<Shard>(), Err(ShardError::NoShards { index: 0 }));
        for bad in ["1", "a/2", "-1/2", "1/2/3", ""] {
            assert_eq!(
                bad.parse::<Shard>(),
                Err(ShardError::Malformed(bad.to_string())),
                "{bad}"
            );
        }
        // every run in exactly one of N shards
        let shards: Vec<Shard> = (0..3).map(|i| Shard::new(i, 3).unwrap()).collect();
        for run in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.holds(run)).count(), 1);
        }
        assert!(Shard::WHOLE.is_whole() && (0..5).all(|r| Shard::WHOLE.holds(r)));
    }
}
