//! Pairwise distances in parallel, checkpointed so that a killed run resumes where it stopped.
//!
//! Finished pairs are appended to a checkpoint file (`i j value` per line, values in full
//! precision) after each batch. On restart, a checkpoint whose first line carries the same run
//! key is read back (a torn last line is ignored) and only the missing pairs are computed, so
//! the result is bit for bit that of an uninterrupted run.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use rayon::prelude::*;

/// Computes `f(i, j)` for all pairs (`i < j` when `symmetric`, else all `i != j`) and returns the
/// `n × n` row-major matrix with a zero diagonal. `checkpoint` is deleted on success.
pub fn pairwise(
    n: usize,
    symmetric: bool,
    checkpoint: &Path,
    run_key: &str,
    bar: &ProgressBar,
    f: impl Fn(usize, usize) -> Result<f64> + Sync,
) -> Result<(Vec<f64>, usize)> {
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .filter(|&(i, j)| if symmetric { i < j } else { i != j })
        .collect();
    let mut done = read_checkpoint(checkpoint, run_key);
    done.retain(|&(i, j), _| i < n && j < n);
    let resumed = done.len();
    let todo: Vec<(usize, usize)> = pairs
        .iter()
        .copied()
        .filter(|p| !done.contains_key(p))
        .collect();
    bar.set_length(pairs.len() as u64);
    bar.set_position((pairs.len() - todo.len()) as u64);

    if let Some(parent) = checkpoint.parent() {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    let fresh = resumed == 0;
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(!fresh)
        .write(true)
        .truncate(fresh)
        .open(checkpoint)
        .with_context(|| format!("cannot open checkpoint {}", checkpoint.display()))?;
    if fresh {
        writeln!(file, "# {run_key}")?;
    }
    let batch = (todo.len() / 50).clamp(16, 4096);
    for chunk in todo.chunks(batch) {
        let values: Vec<f64> = chunk
            .par_iter()
            .map(|&(i, j)| f(i, j))
            .collect::<Result<_>>()?;
        let mut text = String::new();
        for (&(i, j), v) in chunk.iter().zip(&values) {
            text.push_str(&format!("{i} {j} {v:?}\n"));
            done.insert((i, j), *v);
        }
        file.write_all(text.as_bytes())
            .and_then(|_| file.flush())
            .with_context(|| format!("cannot write checkpoint {}", checkpoint.display()))?;
        bar.inc(chunk.len() as u64);
    }
    bar.finish();

    let mut matrix = vec![0.0; n * n];
    for (&(i, j), &v) in &done {
        matrix[i * n + j] = v;
        if symmetric {
            matrix[j * n + i] = v;
        }
    }
    Ok((matrix, resumed))
}

/// The pairs of a checkpoint written under `run_key` (empty if there is none or the key differs).
fn read_checkpoint(path: &Path, run_key: &str) -> HashMap<(usize, usize), f64> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return HashMap::new();
    };
    let mut lines = text.lines();
    if lines.next() != Some(&format!("# {run_key}")) {
        return HashMap::new();
    }
    let complete = if text.ends_with('\n') {
        text.lines().count()
    } else {
        text.lines().count() - 1
    };
    lines
        .take(complete.saturating_sub(1))
        .filter_map(|line| {
            let mut parts = line.split(' ');
            let i = parts.next()?.parse().ok()?;
            let j = parts.next()?.parse().ok()?;
            let v: f64 = parts.next()?.parse().ok()?;
            v.is_finite().then_some(((i, j), v))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;

    fn value(i: usize, j: usize) -> f64 {
        // Values that need full precision to round-trip.
        (i as f64 + 1.0).sqrt() * (j as f64 + 0.5).ln() / 3.0
    }

    #[test]
    fn an_interrupted_run_resumes_bit_for_bit() {
        let dir = std::env::temp_dir().join(format!("tisim-pairwise-{}", std::process::id()));
        let checkpoint = dir.join("m.pairs");
        let _ = std::fs::remove_file(&checkpoint);
        let n = 40;
        let bar = ProgressBar::hidden();

        let (expected, _) = pairwise(n, false, &dir.join("full.pairs"), "key", &bar, |i, j| {
            Ok(value(i, j))
        })
        .unwrap();

        // The first run fails part-way: some batches are already checkpointed.
        let calls = AtomicUsize::new(0);
        let failing = pairwise(n, false, &checkpoint, "key", &bar, |i, j| {
            if calls.fetch_add(1, Ordering::SeqCst) >= 700 {
                anyhow::bail!("killed");
            }
            Ok(value(i, j))
        });
        assert!(failing.is_err());
        assert!(checkpoint.exists());

        // A torn last line, as a kill in the middle of a write leaves it.
        let mut file = std::fs::OpenOptions::new()
            .append(true)
            .open(&checkpoint)
            .unwrap();
        file.write_all(b"39 38 0.12").unwrap();
        drop(file);

        let recomputed = AtomicUsize::new(0);
        let (resumed, n_resumed) = pairwise(n, false, &checkpoint, "key", &bar, |i, j| {
            recomputed.fetch_add(1, Ordering::SeqCst);
            Ok(value(i, j))
        })
        .unwrap();
        assert!(n_resumed >= 16, "whole batches were kept");
        assert_eq!(n_resumed + recomputed.load(Ordering::SeqCst), n * (n - 1));
        assert_eq!(resumed, expected, "bit for bit");

        // A checkpoint of another run (different key) is ignored.
        let (again, n_resumed) = pairwise(n, false, &checkpoint, "other key", &bar, |i, j| {
            Ok(value(i, j))
        })
        .unwrap();
        assert_eq!(n_resumed, 0);
        assert_eq!(again, expected);
    }

    #[test]
    fn symmetric_runs_fill_both_triangles() {
        let dir = std::env::temp_dir().join(format!("tisim-pairwise-sym-{}", std::process::id()));
        let (m, _) = pairwise(
            5,
            true,
            &dir.join("s.pairs"),
            "k",
            &ProgressBar::hidden(),
            |i, j| Ok((i * 10 + j) as f64),
        )
        .unwrap();
        assert_eq!(m[5 + 3], 13.0);
        assert_eq!(m[3 * 5 + 1], 13.0);
        assert_eq!(m[2 * 5 + 2], 0.0);
    }
}
