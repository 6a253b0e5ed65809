//! Files on disk: content hashes, atomic writes, and the cache.
//!
//! Every write goes to a temporary file beside the target and is renamed into place, so a run
//! that is killed leaves either the old file or the new one, never half of one.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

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
    // Unique per process and per call: two threads may write the same entry at once (two
    // sources listing one file), and each must rename its own complete copy.
    static WRITES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let tmp = parent.join(format!(
        ".{}.tmp-{}-{}",
        path.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id(),
        WRITES.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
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

/// A folder of cached results, keyed by a hash of everything they depend on.
///
/// Each entry is `TISIM-CACHE-1`, the payload's length (8 bytes, little-endian), the payload's
/// SHA-256 (32 bytes), then the payload. A read checks all three; an entry that fails (torn,
/// emptied, bit-flipped, or in an older layout) or whose payload does not decode is reported,
/// counted, and treated as missing, so the caller recomputes and overwrites it.
#[derive(Debug, Clone)]
pub struct Cache {
    root: PathBuf,
    damaged: Arc<Mutex<Vec<String>>>,
    /// Entries by path, for a cache in memory (`tisim::api`'s sessions); `None` on disk.
    memory: Option<Arc<Mutex<Entries>>>,
}

/// A cache in memory: each entry's payload by the path it would have on disk (shared, so a
/// read copies no bytes).
type Entries = BTreeMap<PathBuf, Arc<Vec<u8>>>;

const MAGIC: &[u8; 13] = b"TISIM-CACHE-1";
const HEADER: usize = MAGIC.len() + 8 + 32;

impl Cache {
    /// A cache under `root`.
    pub fn new(root: PathBuf) -> Self {
        Self {
            root,
            damaged: Arc::default(),
            memory: None,
        }
    }

    /// A cache holding what this one holds now, on its own from here on in memory (a copy of
    /// the entries), the same folder on disk.
    pub fn snapshot(&self) -> Self {
        Self {
            root: self.root.clone(),
            damaged: Arc::default(),
            memory: self
                .memory
                .as_ref()
                .map(|m| Arc::new(Mutex::new(m.lock().expect("not poisoned").clone()))),
        }
    }

    /// A cache that keeps its entries in memory (under a root that is never written), for as
    /// long as it or a clone of it lives.
    pub fn in_memory() -> Self {
        Self {
            root: PathBuf::from("memory"),
            damaged: Arc::default(),
            memory: Some(Arc::default()),
        }
    }

    fn path(&self, kind: &str, key: &str) -> PathBuf {
        self.root.join(kind).join(format!("{key}.bin"))
    }

    /// The entry for `key` decoded by `decode`, if there is a sound one.
    pub fn get<T>(
        &self,
        kind: &str,
        key: &str,
        decode: impl FnOnce(&[u8]) -> Option<T>,
    ) -> Option<T> {
        self.read(kind, key, decode, false)
    }

    /// As [`Cache::get`], for an entry that no stage recomputes (the cost kept beside a
    /// description or records): a damaged one is reported once and removed, and reads as none.
    pub fn get_or_forget<T>(
        &self,
        kind: &str,
        key: &str,
        decode: impl FnOnce(&[u8]) -> Option<T>,
    ) -> Option<T> {
        self.read(kind, key, decode, true)
    }

    fn read<T>(
        &self,
        kind: &str,
        key: &str,
        decode: impl FnOnce(&[u8]) -> Option<T>,
        forget: bool,
    ) -> Option<T> {
        let path = self.path(kind, key);
        if let Some(memory) = &self.memory {
            // Memory is not torn or flipped as a file can be: the payload, unchecked.
            let payload = memory.lock().expect("not poisoned").get(&path)?.clone();
            return decode(&payload);
        }
        let bytes = std::fs::read(path).ok()?;
        let problem = match check_entry(&bytes) {
            Ok(payload) => match decode(payload) {
                Some(value) => return Some(value),
                None => "its payload does not decode",
            },
            Err(problem) => problem,
        };
        let message = if forget {
            let _ = std::fs::remove_file(self.path(kind, key));
            format!("cache entry {kind}/{key} is damaged ({problem}); forgetting it")
        } else {
            format!("cache entry {kind}/{key} is damaged ({problem}); recomputing it")
        };
        eprintln!("warning: {message}");
        self.damaged.lock().expect("not poisoned").push(message);
        None
    }

    /// Stores `payload` for `key`.
    pub fn put(&self, kind: &str, key: &str, payload: &[u8]) -> Result<()> {
        if let Some(memory) = &self.memory {
            let payload = Arc::new(payload.to_vec());
            memory
                .lock()
                .expect("not poisoned")
                .insert(self.path(kind, key), payload);
            return Ok(());
        }
        let mut bytes = Vec::with_capacity(HEADER + payload.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&Sha256::digest(payload));
        bytes.extend_from_slice(payload);
        write_atomic(&self.path(kind, key), &bytes)
    }

    /// The cache's folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The keys of the entries of `kind` (none if there are none), sorted. Temporary files of
    /// writes under way are not entries.
    pub fn keys(&self, kind: &str) -> Vec<String> {
        self.files(kind, "")
            .iter()
            .filter_map(|path| {
                let name = path.file_name()?.to_str()?;
                (!name.starts_with('.'))
                    .then(|| name.strip_suffix(".bin").map(String::from))
                    .flatten()
            })
            .collect()
    }

    /// The files in the cache's folder `folder` whose names start with `prefix`, sorted (for
    /// files that are not entries too, such as checkpoints and shard markers).
    pub fn files(&self, folder: &str, prefix: &str) -> Vec<PathBuf> {
        if let Some(memory) = &self.memory {
            let folder = self.root.join(folder);
            return memory
                .lock()
                .expect("not poisoned")
                .keys()
                .filter(|path| {
                    path.parent() == Some(&folder)
                        && path
                            .file_name()
                            .is_some_and(|n| n.to_string_lossy().starts_with(prefix))
                })
                .cloned()
                .collect();
        }
        let mut paths: Vec<PathBuf> = std::fs::read_dir(self.root.join(folder))
            .into_iter()
            .flatten()
            .flatten()
            .filter(|entry| entry.file_name().to_string_lossy().starts_with(prefix))
            .map(|entry| entry.path())
            .collect();
        paths.sort();
        paths
    }

    /// The damaged entries met so far (each recomputed), as messages.
    pub fn damaged(&self) -> Vec<String> {
        self.damaged.lock().expect("not poisoned").clone()
    }
}

/// The payload of a cache entry, or what is wrong with it.
fn check_entry(bytes: &[u8]) -> std::result::Result<&[u8], &'static str> {
    if bytes.len() < HEADER || &bytes[..MAGIC.len()] != MAGIC {
        return Err("no tisim cache header");
    }
    let len = u64::from_le_bytes(
        bytes[MAGIC.len()..MAGIC.len() + 8]
            .try_into()
            .expect("8 bytes"),
    );
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != len {
        return Err("wrong length");
    }
    if Sha256::digest(payload).as_slice() != &bytes[MAGIC.len() + 8..HEADER] {
        return Err("checksum mismatch");
    }
    Ok(payload)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cache_in_memory_keeps_entries_and_a_snapshot_goes_its_own_way() {
        let cache = Cache::in_memory();
        let read = |c: &Cache, key: &str| c.get("kind", key, |b| Some(b.to_vec()));
        assert_eq!(read(&cache, "a"), None);
        cache.put("kind", "a", b"first").unwrap();
        assert_eq!(read(&cache, "a").as_deref(), Some(&b"first"[..]));
        assert_eq!(cache.keys("kind"), vec!["a".to_string()]);
        assert!(cache.keys("other").is_empty());
        let snapshot = cache.snapshot();
        cache.put("kind", "b", b"second").unwrap();
        snapshot.put("kind", "c", b"third").unwrap();
        assert_eq!(cache.keys("kind"), vec!["a".to_string(), "b".to_string()]);
        assert_eq!(
            snapshot.keys("kind"),
            vec!["a".to_string(), "c".to_string()]
        );
        // Nothing reached the disk.
        assert!(!cache.root().exists());
    }
}
