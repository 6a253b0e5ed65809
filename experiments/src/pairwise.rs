//! Pairwise comparisons in parallel, checkpointed so that a killed run resumes where it stopped.
//!
//! Finished pairs are appended to a checkpoint file after each batch, one line a pair:
//! `i j PAYLOAD CHECK`, with the record's bytes in hex and the first 16 hex digits of the
//! SHA-256 of `i j PAYLOAD`. On restart, a checkpoint whose first line carries the same run key
//! is read up to its first line that is not whole and sound (a kill in the middle of a write
//! tears the last line); the file is cut back to there before new lines are appended, so a
//! fragment can never merge with the next record. Only the missing pairs are computed, so the
//! result is bit for bit that of an uninterrupted run.

use std::borrow::Cow;
use std::collections::HashMap;
use std::io::{Seek, SeekFrom, Write};
use std::path::Path;

use anyhow::{Context, Result};
use ndarray::Array2;
use rayon::prelude::*;

use crate::codec::{Decoder, Encoder};
use crate::progress::Stage;
use crate::store::sha256_hex;

/// What one comparison of two shapes keeps: its distance, whether its solver converged, and
/// whatever the method wants to keep per pair (a rigid motion, a correspondence, a frontier).
pub trait Record: Clone + Send + Sync + 'static {
    /// The distance from the first shape to the second (units of the method).
    fn distance(&self) -> f64;
    /// Whether the solver converged (true for closed-form methods).
    fn converged(&self) -> bool;
    /// Appends the record's bytes.
    fn encode(&self, out: &mut Encoder);
    /// Reads a record written by [`Record::encode`].
    fn decode(input: &mut Decoder) -> Option<Self>;
    /// The record of the pair turned round: that of (j, i) made from that of (i, j). A
    /// symmetric method keeps one record per pair, and [`PairRecords::get`] turns it round
    /// when asked for the pair the other way, so a record with a direction inside it (GMDS's
    /// two embeddings, each of one shape's probe into the other's model) swaps it here. A
    /// record without one, or of a directed method (whose records are never turned round),
    /// is its own reversal.
    fn reversed(&self) -> Self;
}

/// A record that is just a distance and a convergence flag (methods that keep nothing else).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scalar {
    /// The distance.
    pub value: f64,
    /// Whether the solvers behind it converged.
    pub converged: bool,
}

impl Scalar {
    /// A distance from a closed-form computation.
    pub fn exact(value: f64) -> Self {
        Self {
            value,
            converged: true,
        }
    }
}

impl Record for Scalar {
    fn distance(&self) -> f64 {
        self.value
    }
    fn converged(&self) -> bool {
        self.converged
    }
    fn encode(&self, out: &mut Encoder) {
        out.f64(self.value).bool(self.converged);
    }
    fn decode(input: &mut Decoder) -> Option<Self> {
        Some(Self {
            value: input.f64()?,
            converged: input.bool()?,
        })
    }
    fn reversed(&self) -> Self {
        *self
    }
}

/// The records of every pair of `n` shapes: `(i, j)` for `i != j`, or for a symmetric method
/// only `i < j` (then `(j, i)` reads that record turned round, [`Record::reversed`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PairRecords<R> {
    n: usize,
    symmetric: bool,
    records: Vec<Option<R>>,
}

/// The pairs a call of [`pairwise`] covers: of `n` shapes, `(i, j)` with `i < j` for a
/// symmetric method, in canonical order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pairs {
    /// The number of shapes.
    pub n: usize,
    /// Whether the method is symmetric (one record per unordered pair).
    pub symmetric: bool,
    /// The pairs, in canonical order.
    pub list: Vec<(usize, usize)>,
}

impl Pairs {
    /// Every pair a method computes.
    pub fn all(n: usize, symmetric: bool) -> Self {
        let list = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .filter(|&(i, j)| if symmetric { i < j } else { i != j })
            .collect();
        Self { n, symmetric, list }
    }
}

impl<R: Record> PairRecords<R> {
    /// The pairs a method computes, in their canonical order.
    pub fn pairs(n: usize, symmetric: bool) -> Vec<(usize, usize)> {
        Pairs::all(n, symmetric).list
    }

    /// No records yet.
    pub fn empty(n: usize, symmetric: bool) -> Self {
        Self {
            n,
            symmetric,
            records: vec![None; n * n],
        }
    }

    /// The records of `pairs` that are here, with their pairs (for a shard's entry).
    pub fn of(&self, pairs: &[(usize, usize)]) -> Vec<((usize, usize), R)> {
        pairs
            .iter()
            .filter_map(|&(i, j)| Some(((i, j), self.stored(i, j)?.clone())))
            .collect()
    }

    /// The record of the pair (i, j), shape i first (`None` on the diagonal): for a symmetric
    /// method and `i > j`, the record of (j, i) turned round.
    pub fn get(&self, i: usize, j: usize) -> Option<Cow<'_, R>> {
        if self.symmetric && i > j {
            Some(Cow::Owned(self.stored(j, i)?.reversed()))
        } else {
            self.stored(i, j).map(Cow::Borrowed)
        }
    }

    /// The record kept for the pair, as computed: for a symmetric method, that of (i, j)
    /// with i < j whichever way round it is asked for. Only for what does not depend on the
    /// direction (the distance of a symmetric method, the records' bytes).
    fn stored(&self, i: usize, j: usize) -> Option<&R> {
        let (i, j) = if self.symmetric && i > j {
            (j, i)
        } else {
            (i, j)
        };
        self.records.get(i * self.n + j)?.as_ref()
    }

    /// The records of several runs on the same shapes, combined pair by pair where every run
    /// has that pair (a shard's runs have only its own), `None` when there are none or they
    /// cover different shape sets.
    pub fn merged(parts: &[&PairRecords<R>], merge: impl Fn(&[&R]) -> R) -> Option<Self> {
        let first = parts.first()?;
        if parts
            .iter()
            .any(|p| p.n != first.n || p.symmetric != first.symmetric)
        {
            return None;
        }
        let mut records = vec![None; first.n * first.n];
        for (i, j) in Self::pairs(first.n, first.symmetric) {
            if let Some(of_pair) = parts
                .iter()
                .map(|p| p.stored(i, j))
                .collect::<Option<Vec<&R>>>()
            {
                records[i * first.n + j] = Some(merge(&of_pair));
            }
        }
        Some(Self {
            n: first.n,
            symmetric: first.symmetric,
            records,
        })
    }

    /// `d(i, j)` for every pair, zero on the diagonal.
    #[cfg(test)]
    pub fn directed_matrix(&self) -> Array2<f64> {
        self.directed_matrix_by(R::distance)
    }

    /// `distance(record of (i, j))` for every pair, zero on the diagonal (a symmetric method's
    /// distance does not depend on the direction, so its record is read as stored).
    pub fn directed_matrix_by(&self, distance: impl Fn(&R) -> f64) -> Array2<f64> {
        Array2::from_shape_fn((self.n, self.n), |(i, j)| {
            self.stored(i, j).map_or(0.0, &distance)
        })
    }

    /// How many records say their solver did not converge.
    pub fn non_converged(&self) -> usize {
        self.records
            .iter()
            .flatten()
            .filter(|r| !r.converged())
            .count()
    }

    /// All records as bytes (for the cache).
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Encoder::new();
        out.usize(self.n).bool(self.symmetric);
        for (i, j) in Self::pairs(self.n, self.symmetric) {
            self.stored(i, j).expect("complete").encode(&mut out);
        }
        out.finish()
    }

    /// The inverse of [`PairRecords::encode`], for `n` shapes; `None` for bytes of another shape.
    pub fn decode(bytes: &[u8], n: usize, symmetric: bool) -> Option<Self> {
        let mut input = Decoder::new(bytes);
        if input.usize()? != n || input.bool()? != symmetric {
            return None;
        }
        let mut records = vec![None; n * n];
        for (i, j) in Self::pairs(n, symmetric) {
            records[i * n + j] = Some(R::decode(&mut input)?);
        }
        input.finish(Self {
            n,
            symmetric,
            records,
        })
    }
}

/// The outcome of [`pairwise`].
pub struct PairRun<R> {
    /// Every pair's record.
    pub records: PairRecords<R>,
    /// Pairs read back from a checkpoint.
    pub resumed: usize,
    /// Pairs computed by this call.
    pub computed: usize,
    /// Pairs given as known (from runs of other shape sets, or shards) and not in the
    /// checkpoint, taken from `known`.
    pub known: Vec<(usize, usize)>,
}

/// Computes `compare(i, j)` for every pair of `pairs` not in `known`, resuming from and
/// appending to `checkpoint`. The caller deletes the checkpoint once the result is safe. The
/// records hold `pairs` only.
pub fn pairwise<R: Record>(
    pairs: &Pairs,
    checkpoint: &Path,
    run_key: &str,
    known: HashMap<(usize, usize), R>,
    stage: &Stage,
    compare: impl Fn(usize, usize) -> Result<R> + Sync,
) -> Result<PairRun<R>> {
    let Pairs {
        n,
        symmetric,
        list: ref pairs,
    } = *pairs;
    let header = checkpoint_header(run_key);
    let (mut done, sound_end) = read_checkpoint::<R>(checkpoint, &header, n);
    let resumed = done.len();
    let mut taken = Vec::new();
    for (pair, record) in known {
        if pairs.binary_search(&pair).is_ok() && !done.contains_key(&pair) {
            done.insert(pair, record);
            taken.push(pair);
        }
    }
    taken.sort_unstable();
    let todo: Vec<(usize, usize)> = pairs
        .iter()
        .copied()
        .filter(|p| !done.contains_key(p))
        .collect();
    stage.set_length(pairs.len() as u64, (resumed + taken.len()) as u64);

    if let Some(parent) = checkpoint.parent() {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .read(true)
        .write(true)
        .truncate(false)
        .open(checkpoint)
        .with_context(|| format!("cannot open checkpoint {}", checkpoint.display()))?;
    // Cut a torn or foreign tail (or everything, for another run's file) before appending.
    let keep = sound_end.unwrap_or(0);
    file.set_len(keep)
        .and_then(|_| file.seek(SeekFrom::Start(keep)))
        .and_then(|_| {
            if sound_end.is_none() {
                file.write_all(header.as_bytes())?;
            }
            file.flush()
        })
        .with_context(|| format!("cannot write checkpoint {}", checkpoint.display()))?;

    let batch = (todo.len() / 50).clamp(16, 4096);
    for chunk in todo.chunks(batch) {
        let records: Vec<R> = chunk
            .par_iter()
            .map(|&(i, j)| compare(i, j))
            .collect::<Result<_>>()?;
        let mut text = String::new();
        for (&(i, j), record) in chunk.iter().zip(records) {
            text.push_str(&checkpoint_line(i, j, &record));
            done.insert((i, j), record);
        }
        file.write_all(text.as_bytes())
            .and_then(|_| file.flush())
            .with_context(|| format!("cannot write checkpoint {}", checkpoint.display()))?;
        stage.inc(chunk.len() as u64);
    }
    stage.finish();

    let mut records = vec![None; n * n];
    for ((i, j), record) in done {
        records[i * n + j] = Some(record);
    }
    Ok(PairRun {
        records: PairRecords {
            n,
            symmetric,
            records,
        },
        resumed,
        computed: todo.len(),
        known: taken,
    })
}

fn checkpoint_header(run_key: &str) -> String {
    format!("# tisim checkpoint v2 {run_key}\n")
}

/// How many sound records the checkpoint at `path` of the run `run_key` holds (none for a
/// missing file or another run's).
pub fn checkpointed<R: Record>(path: &Path, run_key: &str, n: usize) -> usize {
    read_checkpoint::<R>(path, &checkpoint_header(run_key), n)
        .0
        .len()
}

fn checkpoint_line<R: Record>(i: usize, j: usize, record: &R) -> String {
    let mut out = Encoder::new();
    record.encode(&mut out);
    let hex: String = out.finish().iter().map(|b| format!("{b:02x}")).collect();
    let body = format!("{i} {j} {hex}");
    let check = &sha256_hex(body.as_bytes())[..16];
    format!("{body} {check}\n")
}

/// A checkpoint line's pair and record, if the line is whole and sound.
fn parse_line<R: Record>(line: &str, n: usize) -> Option<((usize, usize), R)> {
    let (body, check) = line.rsplit_once(' ')?;
    if check.len() != 16 || sha256_hex(body.as_bytes())[..16] != *check {
        return None;
    }
    let mut parts = body.split(' ');
    let i: usize = parts.next()?.parse().ok()?;
    let j: usize = parts.next()?.parse().ok()?;
    let hex = parts.next()?;
    if parts.next().is_some() || i >= n || j >= n || i == j || !hex.len().is_multiple_of(2) {
        return None;
    }
    let bytes = (0..hex.len())
        .step_by(2)
        .map(|k| u8::from_str_radix(hex.get(k..k + 2)?, 16).ok())
        .collect::<Option<Vec<u8>>>()?;
    let mut input = Decoder::new(&bytes);
    let record = R::decode(&mut input)?;
    input.finish(((i, j), record))
}

/// The sound records of a checkpoint written with `header`, and the byte offset where its sound
/// part ends (`None`: no such checkpoint, start afresh).
fn read_checkpoint<R: Record>(
    path: &Path,
    header: &str,
    n: usize,
) -> (HashMap<(usize, usize), R>, Option<u64>) {
    let mut done = HashMap::new();
    let Ok(bytes) = std::fs::read(path) else {
        return (done, None);
    };
    if !bytes.starts_with(header.as_bytes()) {
        return (done, None);
    }
    let mut end = header.len();
    // Whole lines only: the part after the last newline is torn.
    while let Some(offset) = bytes[end..].iter().position(|&b| b == b'\n') {
        let Some(line) = std::str::from_utf8(&bytes[end..end + offset]).ok() else {
            break;
        };
        let Some((pair, record)) = parse_line::<R>(line, n) else {
            break;
        };
        done.insert(pair, record);
        end += offset + 1;
    }
    (done, Some(end as u64))
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;

    fn value(i: usize, j: usize) -> Scalar {
        // Values that need full precision to round-trip.
        Scalar::exact((i as f64 + 1.0).sqrt() * (j as f64 + 0.5).ln() / 3.0)
    }

    fn temp(name: &str) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("tisim-pairwise-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn an_interrupted_run_resumes_bit_for_bit_after_torn_lines() {
        let dir = temp("resume");
        let checkpoint = dir.join("m.pairs");
        let n = 40;
        let stage = Stage::Hidden;
        let expected = pairwise(
            &Pairs::all(n, false),
            &dir.join("full.pairs"),
            "key",
            HashMap::new(),
            &stage,
            |i, j| Ok(value(i, j)),
        )
        .unwrap()
        .records;

        // The first run fails part-way: some batches are already checkpointed.
        let calls = AtomicUsize::new(0);
        let failing = pairwise(
            &Pairs::all(n, false),
            &checkpoint,
            "key",
            HashMap::new(),
            &stage,
            |i, j| {
                if calls.fetch_add(1, Ordering::SeqCst) >= 700 {
                    anyhow::bail!("killed");
                }
                Ok(value(i, j))
            },
        );
        assert!(failing.is_err());
        let whole = std::fs::read_to_string(&checkpoint).unwrap();
        let n_lines = whole.lines().count() - 1;
        assert!(n_lines >= 16);

        // A torn last line: the first half of a real record, as a kill mid-write leaves it.
        let last = whole.lines().last().unwrap().to_string();
        let torn = &last[..last.len() / 2];
        std::fs::write(&checkpoint, format!("{whole}{torn}")).unwrap();
        let recomputed = AtomicUsize::new(0);
        let resumed = pairwise(
            &Pairs::all(n, false),
            &checkpoint,
            "key",
            HashMap::new(),
            &stage,
            |i, j| {
                recomputed.fetch_add(1, Ordering::SeqCst);
                Ok(value(i, j))
            },
        );
        let resumed = resumed.unwrap();
        assert_eq!(resumed.resumed, n_lines, "every whole line is kept");
        assert_eq!(resumed.computed, recomputed.load(Ordering::SeqCst));
        assert_eq!(resumed.resumed + resumed.computed, n * (n - 1));
        assert_eq!(resumed.records, expected, "bit for bit");
        // The torn fragment was cut away: every line of the file now reads back.
        let text = std::fs::read_to_string(&checkpoint).unwrap();
        for line in text.lines().skip(1) {
            assert!(parse_line::<Scalar>(line, n).is_some(), "{line}");
        }

        // A fragment that happens to be a prefix of a valid line ("17 20 0.4" before
        // "17 20 0.4567" in the old format) is refused by the check digits.
        let mut bad = last.clone();
        bad.truncate(bad.len() - 1);
        bad.push(if last.ends_with('0') { '1' } else { '0' });
        assert!(parse_line::<Scalar>(&bad, n).is_none());
        assert!(parse_line::<Scalar>(&last, n).is_some());

        // A checkpoint of another run (different key) is ignored.
        let again = pairwise(
            &Pairs::all(n, false),
            &checkpoint,
            "other key",
            HashMap::new(),
            &stage,
            |i, j| Ok(value(i, j)),
        )
        .unwrap();
        assert_eq!(again.resumed, 0);
        assert_eq!(again.records, expected);
    }

    #[test]
    fn symmetric_runs_read_both_ways_and_round_trip() {
        let dir = temp("sym");
        let run = pairwise(
            &Pairs::all(5, true),
            &dir.join("s.pairs"),
            "k",
            HashMap::new(),
            &Stage::Hidden,
            |i, j| Ok(Scalar::exact((i * 10 + j) as f64)),
        )
        .unwrap();
        assert_eq!(run.computed, 10);
        let m = run.records.directed_matrix();
        assert_eq!(m[[1, 3]], 13.0);
        assert_eq!(m[[3, 1]], 13.0);
        assert_eq!(m[[2, 2]], 0.0);
        let bytes = run.records.encode();
        assert_eq!(
            PairRecords::<Scalar>::decode(&bytes, 5, true).as_ref(),
            Some(&run.records)
        );
        assert!(PairRecords::<Scalar>::decode(&bytes, 6, true).is_none());
        assert!(PairRecords::<Scalar>::decode(&bytes[..bytes.len() - 1], 5, true).is_none());
    }

    /// A record that remembers which way round it was computed.
    #[derive(Debug, Clone, PartialEq)]
    struct Directed {
        first: usize,
        second: usize,
    }

    impl Record for Directed {
        fn distance(&self) -> f64 {
            1.0
        }
        fn converged(&self) -> bool {
            true
        }
        fn encode(&self, out: &mut Encoder) {
            out.usize(self.first).usize(self.second);
        }
        fn decode(input: &mut Decoder) -> Option<Self> {
            Some(Self {
                first: input.usize()?,
                second: input.usize()?,
            })
        }
        fn reversed(&self) -> Self {
            Self {
                first: self.second,
                second: self.first,
            }
        }
    }

    #[test]
    fn a_symmetric_record_asked_for_the_other_way_comes_turned_round() {
        let dir = temp("turned");
        let run = pairwise(
            &Pairs::all(4, true),
            &dir.join("t.pairs"),
            "t",
            HashMap::new(),
            &Stage::Hidden,
            |i, j| {
                assert!(i < j, "a symmetric method computes ({i}, {j})");
                Ok(Directed {
                    first: i,
                    second: j,
                })
            },
        )
        .unwrap();
        for i in 0..4 {
            for j in (0..4).filter(|&j| j != i) {
                let record = run.records.get(i, j).unwrap();
                assert_eq!((record.first, record.second), (i, j));
            }
        }
        // Directed records are read as computed.
        let directed = pairwise(
            &Pairs::all(3, false),
            &dir.join("d.pairs"),
            "d",
            HashMap::new(),
            &Stage::Hidden,
            |i, j| {
                Ok(Directed {
                    first: i,
                    second: j,
                })
            },
        )
        .unwrap();
        let record = directed.records.get(2, 0).unwrap();
        assert_eq!((record.first, record.second), (2, 0));
    }

    #[test]
    fn known_pairs_are_taken_and_not_computed() {
        let dir = temp("known");
        let known: HashMap<(usize, usize), Scalar> = [
            ((0, 2), value(0, 2)),
            ((3, 1), value(3, 1)),
            ((2, 2), value(2, 2)),
        ]
        .into_iter()
        .collect();
        let calls = AtomicUsize::new(0);
        let run = pairwise(
            &Pairs::all(4, false),
            &dir.join("k.pairs"),
            "k",
            known,
            &Stage::Hidden,
            |i, j| {
                assert!((i, j) != (0, 2) && (i, j) != (3, 1), "({i}, {j}) was known");
                calls.fetch_add(1, Ordering::SeqCst);
                Ok(value(i, j))
            },
        )
        .unwrap();
        assert_eq!(
            run.known,
            [(0, 2), (3, 1)],
            "the diagonal pair is not a pair"
        );
        assert_eq!(run.computed, 10);
        assert_eq!(calls.load(Ordering::SeqCst), 10);
        assert_eq!(run.records.get(3, 1).as_deref(), Some(&value(3, 1)));
    }
}
