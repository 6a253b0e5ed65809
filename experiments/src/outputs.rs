//! The files of a results folder: matrices as CSV and NPY, summaries, the manifest, the report.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use ndarray::Array2;
use ndarray_npy::WriteNpyExt;

use crate::store::write_atomic;

/// A square matrix as CSV: a header of names, then one row per shape (full-precision values).
pub fn matrix_csv(names: &[String], values: &Array2<f64>) -> String {
    let mut text = String::from("name");
    for name in names {
        let _ = write!(text, ",{name}");
    }
    text.push('\n');
    for (name, row) in names.iter().zip(values.rows()) {
        text.push_str(name);
        for v in row {
            let _ = write!(text, ",{v}");
        }
        text.push('\n');
    }
    text
}

/// A matrix as a NumPy `.npy` file (little-endian float64), by `ndarray-npy`.
pub fn npy_bytes(values: &Array2<f64>) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    values
        .write_npy(&mut bytes)
        .map_err(|e| anyhow::anyhow!("cannot encode a .npy matrix: {e}"))?;
    Ok(bytes)
}

/// Writes text atomically.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())
}
