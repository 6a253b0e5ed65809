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

/// The `n` x `n` matrix of a `.npy` file as [`npy_bytes`] (or NumPy, for a C-ordered float64
/// matrix) writes it; `None` for anything else.
pub fn npy_matrix(bytes: &[u8], n: usize) -> Option<Array2<f64>> {
    let rest = bytes.strip_prefix(b"\x93NUMPY\x01\x00")?;
    let length = u16::from_le_bytes([*rest.first()?, *rest.get(1)?]) as usize;
    let header = std::str::from_utf8(rest.get(2..2 + length)?).ok()?;
    let expected = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {n}), }}");
    let plain = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {n})}}");
    let header = header.trim_end();
    if header != expected && header != plain {
        return None;
    }
    let data = rest.get(2 + length..)?;
    if data.len() != 8 * n * n {
        return None;
    }
    let values = data
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("chunks of 8")))
        .collect();
    Array2::from_shape_vec((n, n), values).ok()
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

    #[test]
    fn npy_files_read_back() {
        let values = ndarray::array![[0.0, 1.5], [-2.0, 1e-300]];
        let bytes = super::npy_bytes(&values);
        assert_eq!(super::npy_matrix(&bytes, 2), Some(values));
        assert_eq!(super::npy_matrix(&bytes, 3), None, "another shape");
        assert_eq!(
            super::npy_matrix(&bytes[..bytes.len() - 1], 2),
            None,
            "torn"
        );
        assert_eq!(super::npy_matrix(b"not numpy", 2), None);
    }
}
