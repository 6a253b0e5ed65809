//! The files of a results folder: matrices as CSV and NPY, summaries, the manifest, the report.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use crate::store::write_atomic;

/// A matrix as CSV: a header of names, then one row per shape (full-precision values).
pub fn matrix_csv(names: &[String], values: &[f64]) -> String {
    let n = names.len();
    let mut text = String::from("name");
    for name in names {
        let _ = write!(text, ",{name}");
    }
    text.push('\n');
    for i in 0..n {
        text.push_str(&names[i]);
        for j in 0..n {
            let _ = write!(text, ",{}", values[i * n + j]);
        }
        text.push('\n');
    }
    text
}

/// A square matrix as a NumPy `.npy` file (format 1.0, little-endian float64, C order).
pub fn npy_bytes(n: usize, values: &[f64]) -> Vec<u8> {
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {n}), }}");
    // Magic (6) + version (2) + length (2) + header + newline is a multiple of 64.
    while !(10 + header.len() + 1).is_multiple_of(64) {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for v in values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes
}

/// Writes text atomically.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())
}
