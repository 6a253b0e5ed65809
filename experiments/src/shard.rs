//! One config's work split over processes: `tisim run CONFIG --shard K/N` computes shard K of
//! N, and a plain run (or `tisim merge`) then finds every record in the cache.
//!
//! A shard owns every N-th unordered pair of shapes, in the canonical order `(i, j)`, `i < j`
//! (round robin, so that each shard gets pairs from every part of the matrix and the costs even
//! out), and computes, for each method in dependency order, the records of the pairs it owns:
//! `(i, j)` of a symmetric method, `(i, j)` and `(j, i)` of a directed one. A method reads the
//! records of the same pair of the methods it needs, so a shard never waits on another.
//! Describing a shape is done once, by the shard that owns the shape (every N-th), in a first
//! stage (`--describe-only`); a shard that finds a description missing makes it itself.
//!
//! On disk, under the cache (the shared file system):
//! - `shard-pairs/RUN_KEY-KofN.bin`: the records of the pairs that shard K of N owns of the
//!   method run `RUN_KEY` (a cache entry: written to a temporary name and renamed, checksummed);
//! - `checkpoints/RUN_KEY-KofN.pairs`: that shard's checkpoint while it runs (as `pairwise`
//!   writes them), so a killed shard resumes;
//! - `shards/PLAN_KEY/KofN.started`, `.done`, `.failed`: what became of each shard of the
//!   config's plan, for `tisim status`.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use anyhow::Result;

use crate::codec::{Decoder, Encoder};
use crate::pairwise::{Pairs, Record};
use crate::store::{Cache, write_atomic};

/// Shard `index` of `count` (1-based, as a person counts: `1/4` to `4/4`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1 to `count`.
    pub index: usize,
    /// How many shards the work is split into.
    pub count: usize,
}

impl FromStr for Shard {
    type Err = anyhow::Error;

    fn from_str(text: &str) -> Result<Self> {
        let bad = |why: &str| anyhow::anyhow!("--shard {text}: {why}");
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, for example 2/8"))?;
        let parse = |s: &str, what: &str| {
            s.trim()
                .parse::<usize>()
                .map_err(|_| bad(&format!("{what} '{s}' is not a whole number")))
        };
        let (index, count) = (parse(k, "K")?, parse(n, "N")?);
        if count == 0 {
            return Err(bad("N must be at least 1"));
        }
        if index == 0 || index > count {
            return Err(bad(&format!(
                "K counts from 1 to N ({count}); shard {index} does not exist"
            )));
        }
        Ok(Self { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The shard of `count` that computes the pair of shapes `i` and `j` (either way round)
    /// of `n`.
    pub fn owner(count: usize, n: usize, i: usize, j: usize) -> Self {
        let (a, b) = (i.min(j), i.max(j));
        // The rank of (a, b) among the pairs a < b, row by row.
        let rank = a * (2 * n - a - 1) / 2 + (b - a - 1);
        Self {
            index: rank % count + 1,
            count,
        }
    }

    /// Whether this shard computes the pair of shapes `i` and `j` (either way round) of `n`.
    pub fn owns_pair(&self, n: usize, i: usize, j: usize) -> bool {
        Self::owner(self.count, n, i, j) == *self
    }

    /// Whether this shard describes shape `s` in the describe stage.
    pub fn owns_shape(&self, s: usize) -> bool {
        s % self.count == self.index - 1
    }

    /// The shard in file names: `KofN`.
    pub fn tag(&self) -> String {
        format!("{}of{}", self.index, self.count)
    }

    /// Shard K of N from a tag.
    fn from_tag(tag: &str) -> Option<Self> {
        let (k, n) = tag.split_once("of")?;
        format!("{k}/{n}").parse().ok()
    }
}

/// The pairs shard `shard` owns of a method's among `n` shapes (every pair without one).
pub fn pairs(n: usize, symmetric: bool, shard: Option<Shard>) -> Pairs {
    let mut pairs = Pairs::all(n, symmetric);
    if let Some(shard) = shard {
        pairs.list.retain(|&(i, j)| shard.owns_pair(n, i, j));
    }
    pairs
}

/// Records with their pairs `(i, j)`, in canonical order: a shard's share of a method.
pub type PairsRecords<R> = Vec<((usize, usize), R)>;

/// The cache key of shard `shard`'s records of the method run `run_key`.
pub fn records_key(run_key: &str, shard: Shard) -> String {
    format!("{run_key}-{}", shard.tag())
}

/// The checkpoint of shard `shard` of the method run `run_key`.
pub fn checkpoint(cache: &Cache, run_key: &str, shard: Shard) -> PathBuf {
    cache
        .root()
        .join("checkpoints")
        .join(format!("{}.pairs", records_key(run_key, shard)))
}

/// Bytes of the records of `pairs` (a shard's, as computed) among `n` shapes.
pub fn encode_records<R: Record>(
    n: usize,
    symmetric: bool,
    records: &[((usize, usize), R)],
) -> Vec<u8> {
    let mut out = Encoder::new();
    out.usize(n).bool(symmetric).usize(records.len());
    for ((i, j), record) in records {
        out.usize(*i).usize(*j);
        record.encode(&mut out);
    }
    out.finish()
}

/// The inverse of [`encode_records`], for `n` shapes; `None` for bytes of another shape.
pub fn decode_records<R: Record>(
    bytes: &[u8],
    n: usize,
    symmetric: bool,
) -> Option<PairsRecords<R>> {
    let mut input = Decoder::new(bytes);
    if input.usize()? != n || input.bool()? != symmetric {
        return None;
    }
    let count = input.usize()?;
    let mut records = Vec::with_capacity(count.min(n * n));
    for _ in 0..count {
        let (i, j) = (input.usize()?, input.usize()?);
        let valid = i < n && j < n && i != j && (!symmetric || i < j);
        if !valid {
            return None;
        }
        records.push(((i, j), R::decode(&mut input)?));
    }
    input.finish(records)
}

/// Every finished shard's records of the method run `run_key` (of any shard count), with the
/// shards they came from.
pub fn finished_records<R: Record>(
    cache: &Cache,
    run_key: &str,
    n: usize,
    symmetric: bool,
) -> Vec<(Shard, PairsRecords<R>)> {
    let prefix = format!("{run_key}-");
    cache
        .keys("shard-pairs")
        .into_iter()
        .filter_map(|key| {
            let shard = Shard::from_tag(key.strip_prefix(&prefix)?)?;
            let records = cache.get("shard-pairs", &key, |bytes| {
                decode_records::<R>(bytes, n, symmetric)
            })?;
            Some((shard, records))
        })
        .collect()
}

/// A merge that found pairs no finished shard computed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unfinished {
    /// The method.
    pub method: String,
    /// Pairs missing, of `total`.
    pub missing: usize,
    /// The method's pairs.
    pub total: usize,
    /// The shard count of the split.
    pub count: usize,
    /// The shards (1 to `count`) that own the missing pairs.
    pub shards: Vec<usize>,
}

impl fmt::Display for Unfinished {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} of {} pairs are in no finished shard's records; shards {} of {} have not finished it",
            self.method,
            self.missing,
            self.total,
            list(&self.shards),
            self.count
        )
    }
}

impl std::error::Error for Unfinished {}

/// `1, 4, 5`.
pub fn list(shards: &[usize]) -> String {
    shards
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// What became of one shard of a plan.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ShardState {
    /// No marker: never started here.
    NotStarted,
    /// Started and neither finished nor failed: running, or killed.
    Started,
    /// Finished every method.
    Done,
    /// Stopped with an error (its message).
    Failed(String),
}

/// The folder of a plan's shard markers.
fn markers(cache: &Cache, plan_key: &str) -> PathBuf {
    cache.root().join("shards").join(plan_key)
}

/// Marks shard `shard` of the plan `plan_key` as started (clearing an earlier outcome).
pub fn mark_started(cache: &Cache, plan_key: &str, shard: Shard) -> Result<()> {
    let dir = markers(cache, plan_key);
    for end in ["done", "failed"] {
        let _ = std::fs::remove_file(dir.join(format!("{}.{end}", shard.tag())));
    }
    write_atomic(&dir.join(format!("{}.started", shard.tag())), b"")
}

/// Marks the shard's outcome: done, or failed with `error`.
pub fn mark_finished(
    cache: &Cache,
    plan_key: &str,
    shard: Shard,
    error: Option<&str>,
) -> Result<()> {
    let dir = markers(cache, plan_key);
    match error {
        None => write_atomic(&dir.join(format!("{}.done", shard.tag())), b""),
        Some(e) => write_atomic(&dir.join(format!("{}.failed", shard.tag())), e.as_bytes()),
    }
}

/// The shard counts the plan `plan_key` was split into here, and each shard's state.
pub fn states(cache: &Cache, plan_key: &str) -> Vec<(usize, Vec<ShardState>)> {
    let dir = markers(cache, plan_key);
    let mut counts: Vec<usize> = cache
        .files(&format!("shards/{plan_key}"), "")
        .iter()
        .filter_map(|path| {
            let name = path.file_name()?.to_str()?;
            Shard::from_tag(name.split('.').next()?).map(|s| s.count)
        })
        .collect();
    counts.sort_unstable();
    counts.dedup();
    counts
        .into_iter()
        .map(|count| {
            let states = (1..=count)
                .map(|index| state(&dir, Shard { index, count }))
                .collect();
            (count, states)
        })
        .collect()
}

fn state(dir: &Path, shard: Shard) -> ShardState {
    let marker = |end: &str| dir.join(format!("{}.{end}", shard.tag()));
    if marker("done").exists() {
        ShardState::Done
    } else if let Ok(error) = std::fs::read_to_string(marker("failed")) {
        ShardState::Failed(error)
    } else if marker("started").exists() {
        ShardState::Started
    } else {
        ShardState::NotStarted
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pairwise::Scalar;

    #[test]
    fn specs_are_checked() {
        assert_eq!(
            "2/4".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 4 }
        );
        assert_eq!("4/4".parse::<Shard>().unwrap().to_string(), "4/4");
        for (bad, says) in [
            ("0/4", "counts from 1"),
            ("5/4", "shard 5 does not exist"),
            ("a/b", "'a' is not a whole number"),
            ("3", "expected K/N"),
            ("1/0", "at least 1"),
            ("-1/4", "is not a whole number"),
        ] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn every_pair_has_one_owner_and_the_shares_are_even() {
        for (n, count) in [(2, 1), (7, 3), (30, 4), (5, 20)] {
            let mut owned = vec![0usize; count];
            for i in 0..n {
                for j in (0..n).filter(|&j| j != i) {
                    let owners: Vec<usize> = (1..=count)
                        .filter(|&index| Shard { index, count }.owns_pair(n, i, j))
                        .collect();
                    assert_eq!(owners.len(), 1, "({i}, {j}) of {n} in {count} shards");
                    assert!(
                        Shard {
                            index: owners[0],
                            count
                        }
                        .owns_pair(n, j, i)
                    );
                    if i < j {
                        owned[owners[0] - 1] += 1;
                    }
                }
            }
            let (lo, hi) = (owned.iter().min().unwrap(), owned.iter().max().unwrap());
            assert!(hi - lo <= 1, "{n} shapes, {count} shards: {owned:?}");
        }
    }

    #[test]
    fn records_round_trip_and_refuse_other_shapes() {
        let records = vec![
            ((0, 2), Scalar::exact(0.5)),
            ((3, 1), Scalar::exact(2.0_f64.sqrt())),
        ];
        let bytes = encode_records(4, false, &records);
        assert_eq!(decode_records::<Scalar>(&bytes, 4, false), Some(records));
        assert_eq!(decode_records::<Scalar>(&bytes, 5, false), None);
        assert_eq!(decode_records::<Scalar>(&bytes, 4, true), None);
        assert_eq!(
            decode_records::<Scalar>(&bytes[..bytes.len() - 1], 4, false),
            None
        );
        // A symmetric entry with a pair the wrong way round is not one.
        let turned = encode_records(4, true, &[((2, 1), Scalar::exact(1.0))]);
        assert_eq!(decode_records::<Scalar>(&turned, 4, true), None);
    }
}
