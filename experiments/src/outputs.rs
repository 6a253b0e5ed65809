//! The files of a results folder: matrices as CSV and NPY, summaries, the manifest, the report.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use ndarray::Array2;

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

/// A matrix as a NumPy `.npy` file: format version 1.0, little-endian float64 in row-major
/// order, the header padded with spaces so that the data starts at a multiple of 64 bytes (as
/// NumPy writes it). Written here rather than by `ndarray-npy`, whose header parser pulls in a
/// grammar crate (`pest`) that the runner, which only writes, does not need.
pub fn npy_bytes(values: &Array2<f64>) -> Vec<u8> {
    let (rows, columns) = values.dim();
    let mut header =
        format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, {columns})}}");
    const MAGIC: &[u8] = b"\x93NUMPY\x01\x00";
    // The magic, the header's two-byte length, the header and its closing newline.
    while !(MAGIC.len() + 2 + header.len() + 1).is_multiple_of(64) {
        header.push(' ');
    }
    header.push('\n');
    let length = u16::try_from(header.len()).expect("a two-number shape fits a version 1.0 header");
    let mut bytes = Vec::with_capacity(MAGIC.len() + 2 + header.len() + 8 * values.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&length.to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for v in values.iter() {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes
}

/// Writes text atomically.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    /// The bytes NumPy 1.x and 2.x (and `ndarray-npy`, which wrote the committed files) give
    /// `np.save` of `np.array([[0.0, 1.5, -2.0], [3.0, 4.0, 5.0]])`: header and data.
    #[test]
    fn npy_files_are_numpys() {
        let values = ndarray::array![[0.0, 1.5, -2.0], [3.0, 4.0, 5.0]];
        let bytes = super::npy_bytes(&values);
        let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3)}";
        assert_eq!(&bytes[..10], b"\x93NUMPY\x01\x00\x76\x00");
        assert_eq!(&bytes[10..10 + header.len()], header.as_bytes());
        assert!(bytes[10 + header.len()..127].iter().all(|&b| b == b' '));
        assert_eq!(bytes[127], b'\n');
        let data: Vec<f64> = bytes[128..]
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(data, [0.0, 1.5, -2.0, 3.0, 4.0, 5.0]);
    }
}
