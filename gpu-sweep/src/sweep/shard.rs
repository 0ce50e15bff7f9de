//! `--shard K/N`: one slice of a sweep, for a cluster's job array.
//!
//! Shard K of N runs the instances whose index i has i mod N = K (round
//! robin, so every shard gets a fair share of every algorithm and step size,
//! and so about the same amount of work), in its own directory
//! `<out>/shard-K-of-N/`. `acrl merge <out>` joins them.

use std::fmt;

use crate::cli_error::CliError;

/// One slice of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// K, in 0..count.
    pub index: u64,
    /// N ≥ 1.
    pub count: u64,
}

impl Shard {
    /// Parses `K/N` (the text of `--shard`).
    pub fn parse(text: &str) -> Result<Self, CliError> {
        let bad = |why: &str| CliError::flag("--shard", format!("{why}, got `{text}`"));
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, e.g. 0/100"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| bad("K must be a whole number"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| bad("N must be a whole number"))?;
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if k >= n {
            return Err(bad("K must be in 0..N (K = 0 is the first shard)"));
        }
        Ok(Self { index: k, count: n })
    }

    /// Whether instance `index` belongs to this shard.
    pub fn contains(self, index: u64) -> bool {
        index % self.count == self.index
    }

    /// The number of instances of a sweep of `total` that are this shard's.
    pub fn size(self, total: u64) -> u64 {
        total / self.count + u64::from(total % self.count > self.index)
    }

    /// The shard a name `shard-K-of-N` followed by `suffix` names (`""` for
    /// a directory, `".csv.gz"` for a compact file), written exactly as
    /// [`Shard::dir_name`] writes it (no leading zeros), with K in 0..N.
    pub fn from_name(name: &str, suffix: &str) -> Option<Self> {
        let (k, n) = name
            .strip_prefix("shard-")?
            .strip_suffix(suffix)?
            .split_once("-of-")?;
        let s = Self {
            index: k.parse().ok()?,
            count: n.parse().ok()?,
        };
        (s.index < s.count && format!("{}{suffix}", s.dir_name()) == name).then_some(s)
    }

    /// The shard's directory name, `shard-K-of-N`.
    pub fn dir_name(self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_add_up() {
        for total in 0..20 {
            for n in 1..6 {
                let sum: u64 = (0..n)
                    .map(|k| Shard { index: k, count: n }.size(total))
                    .sum();
                assert_eq!(sum, total);
                for k in 0..n {
                    let s = Shard { index: k, count: n };
                    assert_eq!(
                        s.size(total),
                        (0..total).filter(|&i| s.contains(i)).count() as u64
                    );
                }
            }
        }
    }

    #[test]
    fn parses_and_refuses() {
        assert_eq!(
            Shard::parse("3/10").unwrap(),
            Shard {
                index: 3,
                count: 10
            }
        );
        for bad in ["3", "10/10", "1/0", "a/2", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
