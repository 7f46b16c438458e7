//! A shard of a study, `K/N`: every work item whose index is K-1 modulo N, so N machines split
//! a study without talking to each other. (Bookkeeping; no paper equation.)

use crate::error::{Error, Result};

/// `K/N`: this is shard K of N (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` with 1 <= K <= N.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = |why: &str| Error::param("shard", text, why.to_string());
        let (k, n) = text.split_once('/').ok_or_else(|| bad("expected K/N, e.g. 2/8"))?;
        let k: usize = k.trim().parse().map_err(|_| bad("K is not a whole number"))?;
        let n: usize = n.trim().parse().map_err(|_| bad("N is not a whole number"))?;
        if n == 0 {
            return Err(bad("need 1 <= K <= N"));
        }
        if k == 0 {
            return Err(bad("K is 1-based (1..=N); for 0-based task IDs, e.g. of --array=0-7, use --shard-index ID --shard-count N"));
        }
        if k > n {
            return Err(bad("need 1 <= K <= N"));
        }
        Ok(Shard { k, n })
    }

    /// Shard `index` (0-based) of `count`; `names` are the two values' names for errors (the
    /// options or environment variables they came from).
    pub fn from_index(index: &str, count: &str, names: (&str, &str)) -> Result<Self> {
        let n: usize = count.trim().parse().map_err(|_| Error::param(names.1, count, "not a whole number"))?;
        if n == 0 {
            return Err(Error::param(names.1, count, "need at least one shard"));
        }
        let i: usize = index.trim().parse().map_err(|_| Error::param(names.0, index, "not a whole number"))?;
        if i >= n {
            return Err(Error::param(names.0, index, format!("is 0-based and must be below {} = {n} (0..={}); for 1-based numbers use --shard K/N", names.1, n - 1)));
        }
        Ok(Shard { k: i + 1, n })
    }

    /// Whether `1 <= K <= N`.
    pub fn is_valid(&self) -> bool {
        self.n >= 1 && self.k >= 1 && self.k <= self.n
    }

    /// Whether work item `i` belongs to this shard.
    pub fn owns(&self, i: usize) -> bool {
        self.n > 0 && i % self.n == self.k.wrapping_sub(1)
    }
}
