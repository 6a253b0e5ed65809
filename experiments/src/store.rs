//! Files on disk: content hashes, atomic writes, and the per-shape cache.
//!
//! Every write goes to a temporary file beside the target and is renamed into place, so a run
//! that is killed leaves either the old file or the new one, never half of one.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use sha2::{Digest, Sha256};

/// The SHA-256 of some bytes, as 64 hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// A hash of a mesh's exact content (positions and triangles), the key of everything computed
/// from it.
pub fn mesh_hash(mesh: &mesh::Mesh) -> String {
    let mut hasher = Sha256::new();
    for p in mesh.positions() {
        for c in p {
            hasher.update(c.to_le_bytes());
        }
    }
    hasher.update(b"|");
    for t in mesh.triangles() {
        for v in t {
            hasher.update(v.to_le_bytes());
        }
    }
    hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Writes `bytes` to `path` atomically, creating parent folders.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let parent = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent)
        .with_context(|| format!("cannot create folder {}", parent.display()))?;
    let tmp = parent.join(format!(
        ".{}.tmp-{}",
        path.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> std::io::Result<()> {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}

/// A folder of cached per-shape results, keyed by a hash of everything they depend on.
#[derive(Debug, Clone)]
pub struct Cache {
    root: PathBuf,
}

impl Cache {
    /// A cache under `root`.
    pub fn new(root: PathBuf) -> Self {
        Self { root }
    }

    fn path(&self, kind: &str, key: &str) -> PathBuf {
        self.root.join(kind).join(format!("{key}.bin"))
    }

    /// The cached bytes for `key`, if any.
    pub fn get(&self, kind: &str, key: &str) -> Option<Vec<u8>> {
        std::fs::read(self.path(kind, key)).ok()
    }

    /// Stores bytes for `key`.
    pub fn put(&self, kind: &str, key: &str, bytes: &[u8]) -> Result<()> {
        write_atomic(&self.path(kind, key), bytes)
    }
}

/// Little-endian f64s to bytes.
pub fn f64s_to_bytes(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Bytes to little-endian f64s (`None` if the length is not a multiple of 8).
pub fn bytes_to_f64s(bytes: &[u8]) -> Option<Vec<f64>> {
    if !bytes.len().is_multiple_of(8) {
        return None;
    }
    Some(
        bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect(),
    )
}

/// A mesh and a note (the repairs made when it was read) as bytes, for the cache.
pub fn mesh_to_bytes(mesh: &mesh::Mesh, note: &str) -> Vec<u8> {
    let mut bytes =
        Vec::with_capacity(24 + note.len() + 24 * mesh.n_vertices() + 12 * mesh.n_triangles());
    for count in [mesh.n_vertices(), mesh.n_triangles(), note.len()] {
        bytes.extend_from_slice(&(count as u64).to_le_bytes());
    }
    bytes.extend_from_slice(note.as_bytes());
    for p in mesh.positions() {
        for c in p {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in mesh.triangles() {
        for v in t {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    bytes
}

/// The inverse of [`mesh_to_bytes`]; `None` for bytes that are not such a record (a damaged
/// cache entry is recomputed, never trusted).
pub fn mesh_from_bytes(bytes: &[u8]) -> Option<(mesh::Mesh, String)> {
    let word = |k: usize| -> Option<usize> {
        Some(u64::from_le_bytes(bytes.get(8 * k..8 * k + 8)?.try_into().ok()?) as usize)
    };
    let (n_vertices, n_triangles, note_len) = (word(0)?, word(1)?, word(2)?);
    let note_end = 24usize.checked_add(note_len)?;
    let positions_end = note_end.checked_add(n_vertices.checked_mul(24)?)?;
    let end = positions_end.checked_add(n_triangles.checked_mul(12)?)?;
    if bytes.len() != end {
        return None;
    }
    let note = String::from_utf8(bytes[24..note_end].to_vec()).ok()?;
    let f = |i: usize| f64::from_le_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
    let u = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().expect("4 bytes"));
    let positions = (0..n_vertices)
        .map(|v| [0, 1, 2].map(|k| f(note_end + 24 * v + 8 * k)))
        .collect();
    let triangles = (0..n_triangles)
        .map(|t| [0, 1, 2].map(|k| u(positions_end + 12 * t + 4 * k)))
        .collect();
    let mesh = mesh::Mesh::new(positions, triangles).ok()?;
    Some((mesh, note))
}
