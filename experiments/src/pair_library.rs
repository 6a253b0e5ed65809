//! Pair records reused across shape sets.
//!
//! A method's finished records are cached under a key of its parameters and the whole list of
//! shapes, so a run on another set (a subset, a superset, the same shapes welded differently)
//! misses that entry. Yet a record depends on one pair only: `compare` sees the two shapes'
//! descriptions (each made from one shape) and the records of the same pair of the methods it
//! needs (see [`crate::methods::Method::compare`]). So beside each finished entry the library
//! keeps the shapes it covers, and an index of the entries by the method's *pair identity*
//! (its parameters and, recursively, those of the methods it needs, without the shape list).
//! A run that misses its own entry takes every pair it shares with an indexed entry from there.
//!
//! Entries: `pairs-shapes/RUN_KEY` (text: `symmetric` or `directed`, then one shape hash per
//! line, in the order of that run) and `pairs-index/SHA256(IDENTITY)` (text: the identity, then
//! one run key per line).

use std::collections::HashMap;

use anyhow::Result;

use crate::pairwise::{PairRecords, Record};
use crate::store::{Cache, sha256_hex};

/// Notes that the finished entry `run_key` of the method `identity` covers `hashes` (the
/// shapes in that run's order).
pub fn remember(
    cache: &Cache,
    identity: &str,
    run_key: &str,
    hashes: &[String],
    symmetric: bool,
) -> Result<()> {
    let index_key = sha256_hex(identity.as_bytes());
    let mut runs = cache
        .get("pairs-index", &index_key, |bytes| {
            parse_index(bytes, identity)
        })
        .unwrap_or_default();
    if !runs.iter().any(|r| r == run_key) {
        runs.push(run_key.to_string());
        let mut text = format!("{identity}\n");
        for run in &runs {
            text.push_str(&format!("{run}\n"));
        }
        cache.put("pairs-index", &index_key, text.as_bytes())?;
    }
    let mut shapes = String::from(if symmetric {
        "symmetric\n"
    } else {
        "directed\n"
    });
    for hash in hashes {
        shapes.push_str(&format!("{hash}\n"));
    }
    if cache.get("pairs-shapes", run_key, |bytes| {
        Some(bytes == shapes.as_bytes())
    }) != Some(true)
    {
        cache.put("pairs-shapes", run_key, shapes.as_bytes())?;
    }
    Ok(())
}

/// Pair records by pair `(i, j)`, with the key of the finished entry each came from.
pub type Recalled<R> = (HashMap<(usize, usize), R>, HashMap<(usize, usize), String>);

/// The records of the pairs of `hashes` (this run's shapes) that finished entries of the method
/// `identity` other than `run_key` (this run's own) hold, by pair `(i, j)` in this run's
/// numbering (`i < j` for a symmetric method), and the run key of the entry each came from.
pub fn recall<R: Record>(
    cache: &Cache,
    identity: &str,
    run_key: &str,
    hashes: &[String],
    symmetric: bool,
) -> Recalled<R> {
    let mut found = HashMap::new();
    let mut origin = HashMap::new();
    let index_key = sha256_hex(identity.as_bytes());
    let Some(runs) = cache.get("pairs-index", &index_key, |bytes| {
        parse_index(bytes, identity)
    }) else {
        return (found, origin);
    };
    for run in runs.iter().filter(|r| *r != run_key) {
        let Some(there) = cache.get("pairs-shapes", run, |bytes| parse_shapes(bytes, symmetric))
        else {
            continue;
        };
        // Where each of this run's shapes sits in that one.
        let position: Vec<Option<usize>> = hashes
            .iter()
            .map(|h| there.iter().position(|t| t == h))
            .collect();
        if position.iter().filter(|p| p.is_some()).count() < 2 {
            continue;
        }
        let Some(records) = cache.get("pairs", run, |bytes| {
            PairRecords::<R>::decode(bytes, there.len(), symmetric)
        }) else {
            continue;
        };
        for (i, j) in PairRecords::<R>::pairs(hashes.len(), symmetric) {
            if found.contains_key(&(i, j)) {
                continue;
            }
            // That run may list the two the other way round: `get` turns its record round.
            if let (Some(a), Some(b)) = (position[i], position[j])
                && let Some(record) = records.get(a, b)
            {
                found.insert((i, j), record.into_owned());
                origin.insert((i, j), run.clone());
            }
        }
    }
    (found, origin)
}

/// The run keys of an index entry, if it is the index of `identity` (a hash collision or a
/// damaged entry reads as none).
fn parse_index(bytes: &[u8], identity: &str) -> Option<Vec<String>> {
    let text = std::str::from_utf8(bytes).ok()?;
    let mut lines = text.lines();
    (lines.next()? == identity).then(|| lines.map(String::from).collect())
}

/// The shape hashes of a shapes entry of the given symmetry.
fn parse_shapes(bytes: &[u8], symmetric: bool) -> Option<Vec<String>> {
    let text = std::str::from_utf8(bytes).ok()?;
    let mut lines = text.lines();
    let kind = lines.next()?;
    (kind == if symmetric { "symmetric" } else { "directed" })
        .then(|| lines.map(String::from).collect())
}
