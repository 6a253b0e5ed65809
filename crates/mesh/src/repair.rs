//! Safe repairs applied when a mesh is built from a file: duplicate vertices merged, degenerate
//! and duplicate faces dropped, unreferenced vertices removed, small components optionally
//! dropped. Every repair is counted in a [`RepairReport`].

use std::collections::HashMap;

use crate::error::{Location, MeshError};
use crate::mesh::Mesh;
use crate::vec3::{self, Vec3};

/// What to do with several connected components.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ComponentPolicy {
    /// Keep every component.
    #[default]
    KeepAll,
    /// Keep only the component with the most vertices (ties: the one with the smallest vertex).
    KeepLargest,
}

/// Which repairs to apply. The default applies all of them and keeps all components.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RepairOptions {
    /// Merge vertices with bit-identical coordinates into the first of them.
    pub merge_duplicate_vertices: bool,
    /// Drop triangles of zero area (up to rounding), including those collapsed by merging.
    pub drop_degenerate_faces: bool,
    /// Drop triangles that repeat an earlier one's vertex set (in any order).
    pub drop_duplicate_faces: bool,
    /// Remove vertices that no triangle uses.
    pub remove_unreferenced_vertices: bool,
    /// What to do with several connected components.
    pub components: ComponentPolicy,
}

impl Default for RepairOptions {
    fn default() -> Self {
        Self {
            merge_duplicate_vertices: true,
            drop_degenerate_faces: true,
            drop_duplicate_faces: true,
            remove_unreferenced_vertices: true,
            components: ComponentPolicy::KeepAll,
        }
    }
}

impl RepairOptions {
    /// No repair at all: the mesh is exactly what the file holds (polygons are still
    /// triangulated). Faces that the repairs would drop are kept, so that counts match headers.
    pub fn none() -> Self {
        Self {
            merge_duplicate_vertices: false,
            drop_degenerate_faces: false,
            drop_duplicate_faces: false,
            remove_unreferenced_vertices: false,
            components: ComponentPolicy::KeepAll,
        }
    }
}

/// What was read and what the repairs changed.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RepairReport {
    /// Vertices in the file.
    pub n_vertices_read: usize,
    /// Faces (polygons) in the file.
    pub n_faces_read: usize,
    /// Faces with more than three corners, split into a fan of triangles from their first corner.
    pub polygons_triangulated: usize,
    /// Vertices merged into an earlier vertex with identical coordinates.
    pub duplicate_vertices_merged: usize,
    /// Triangles of zero area dropped.
    pub degenerate_faces_dropped: usize,
    /// Triangles that repeated an earlier one, dropped.
    pub duplicate_faces_dropped: usize,
    /// Connected components before any was dropped (counting only vertices that triangles use).
    pub components_found: usize,
    /// Components dropped by [`ComponentPolicy::KeepLargest`].
    pub components_dropped: usize,
    /// Vertices removed because no remaining triangle uses them.
    pub unreferenced_vertices_removed: usize,
    /// For each vertex of the file, its index in the mesh (or `None` if it was removed).
    pub vertex_map: Vec<Option<u32>>,
}

impl RepairReport {
    /// Whether no repair changed anything.
    pub fn is_clean(&self) -> bool {
        self.duplicate_vertices_merged == 0
            && self.degenerate_faces_dropped == 0
            && self.duplicate_faces_dropped == 0
            && self.components_dropped == 0
            && self.unreferenced_vertices_removed == 0
    }

    /// A one-line human-readable summary of the repairs ("no repairs" if none).
    pub fn summary(&self) -> String {
        let parts: Vec<String> = [
            (self.polygons_triangulated, "polygons triangulated"),
            (self.duplicate_vertices_merged, "duplicate vertices merged"),
            (self.degenerate_faces_dropped, "degenerate faces dropped"),
            (self.duplicate_faces_dropped, "duplicate faces dropped"),
            (self.components_dropped, "components dropped"),
            (
                self.unreferenced_vertices_removed,
                "unreferenced vertices removed",
            ),
        ]
        .iter()
        .filter(|(n, _)| *n > 0)
        .map(|(n, what)| format!("{n} {what}"))
        .collect();
        if parts.is_empty() {
            "no repairs".into()
        } else {
            parts.join(", ")
        }
    }
}

/// Polygons as read from a file, already checked by the reader (indices in range, no repeats,
/// at least three corners, finite coordinates).
#[derive(Debug, Clone, Default)]
pub struct PolygonSoup {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Corners of all faces, concatenated.
    pub corners: Vec<u32>,
    /// `n_faces + 1` offsets into `corners`.
    pub face_offsets: Vec<usize>,
}

impl PolygonSoup {
    /// An empty soup.
    pub fn new() -> Self {
        Self {
            positions: Vec::new(),
            corners: Vec::new(),
            face_offsets: vec![0],
        }
    }

    /// Number of faces.
    pub fn n_faces(&self) -> usize {
        self.face_offsets.len() - 1
    }

    /// Appends one face.
    pub fn push_face(&mut self, corners: &[u32]) {
        self.corners.extend_from_slice(corners);
        self.face_offsets.push(self.corners.len());
    }

    fn face(&self, face_idx: usize) -> &[u32] {
        &self.corners[self.face_offsets[face_idx]..self.face_offsets[face_idx + 1]]
    }
}

/// Triangulates and repairs a polygon soup into a [`Mesh`], naming `at` in errors.
pub fn build_mesh(
    soup: PolygonSoup,
    options: &RepairOptions,
    at: &Location,
) -> Result<(Mesh, RepairReport), MeshError> {
    let n_read = soup.positions.len();
    let mut report = RepairReport {
        n_vertices_read: n_read,
        n_faces_read: soup.n_faces(),
        ..RepairReport::default()
    };
    if n_read == 0 {
        return Err(MeshError::Empty {
            at: at.clone(),
            what: "no vertices".into(),
        });
    }
    if soup.n_faces() == 0 {
        return Err(MeshError::Empty {
            at: at.clone(),
            what: "no faces".into(),
        });
    }

    // A soup built in code (`push_face`) is not checked as a parsed file is.
    for face_idx in 0..soup.n_faces() {
        let face = soup.face(face_idx);
        if face.len() < 3 {
            return Err(MeshError::TooFewCorners {
                at: at.clone(),
                face_idx,
                n_corners: face.len(),
            });
        }
        if let Some(&v) = face.iter().find(|&&v| v as usize >= n_read) {
            return Err(MeshError::IndexOutOfRange {
                at: at.clone(),
                face_idx,
                vertex_idx: i64::from(v),
                n_vertices: n_read,
            });
        }
    }

    // 1. Duplicate vertices map to the first vertex with the same coordinates.
    let merged_into: Vec<u32> = if options.merge_duplicate_vertices {
        let mut first_with: HashMap<[u64; 3], u32> = HashMap::with_capacity(n_read);
        soup.positions
            .iter()
            .enumerate()
            .map(|(v, p)| {
                let key = p.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
                *first_with.entry(key).or_insert(v as u32)
            })
            .collect()
    } else {
        (0..n_read as u32).collect()
    };
    report.duplicate_vertices_merged = merged_into
        .iter()
        .enumerate()
        .filter(|&(v, &m)| m as usize != v)
        .count();

    // 2. Fan triangulation, 3. degenerate faces, 4. duplicate faces.
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(soup.corners.len());
    let mut seen = std::collections::HashSet::new();
    for face_idx in 0..soup.n_faces() {
        let face = soup.face(face_idx);
        if face.len() > 3 {
            report.polygons_triangulated += 1;
        }
        for k in 1..face.len() - 1 {
            let t = [face[0], face[k], face[k + 1]].map(|v| merged_into[v as usize]);
            if options.drop_degenerate_faces && is_degenerate(&soup.positions, t) {
                report.degenerate_faces_dropped += 1;
                continue;
            }
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                // Collapsed by merging: never valid in a mesh, whatever the options say.
                report.degenerate_faces_dropped += 1;
                continue;
            }
            if options.drop_duplicate_faces {
                let mut key = t;
                key.sort_unstable();
                if !seen.insert(key) {
                    report.duplicate_faces_dropped += 1;
                    continue;
                }
            }
            triangles.push(t);
        }
    }
    if triangles.is_empty() {
        return Err(MeshError::Empty {
            at: at.clone(),
            what: format!("no faces remain after repairs ({})", report.summary()),
        });
    }

    // 5. Components.
    let full = Mesh::checked(soup.positions, triangles, at)?;
    let components = full.connected_components();
    let mut used = vec![false; n_read];
    for t in full.triangles() {
        for &v in t {
            used[v as usize] = true;
        }
    }
    let mut used_components: Vec<u32> = (0..n_read)
        .filter(|&v| used[v])
        .map(|v| components.vertex_component[v])
        .collect();
    used_components.sort_unstable();
    used_components.dedup();
    report.components_found = used_components.len();
    // Labels are ordered by decreasing size, so the first used label is the largest component.
    let keep_component = match options.components {
        ComponentPolicy::KeepAll => None,
        ComponentPolicy::KeepLargest => used_components.first().copied(),
    };
    if keep_component.is_some() {
        report.components_dropped = report.components_found - 1;
    }
    let (positions, triangles) = (full.positions().to_vec(), full.triangles().to_vec());
    let triangles: Vec<[u32; 3]> = match keep_component {
        None => triangles,
        Some(c) => triangles
            .into_iter()
            .filter(|t| components.vertex_component[t[0] as usize] == c)
            .collect(),
    };

    // 6. Compaction.
    let mut referenced = vec![false; n_read];
    for t in &triangles {
        for &v in t {
            referenced[v as usize] = true;
        }
    }
    // Merged duplicates always go (their twin stands for them); unused vertices go unless the
    // caller keeps them, and vertices of dropped components always go.
    let keep_unused = !options.remove_unreferenced_vertices && keep_component.is_none();
    let keep: Vec<bool> = (0..n_read)
        .map(|v| merged_into[v] as usize == v && (referenced[v] || keep_unused))
        .collect();
    let mut new_index = vec![None; n_read];
    let mut new_positions = Vec::with_capacity(n_read);
    for v in 0..n_read {
        if keep[v] {
            new_index[v] = Some(new_positions.len() as u32);
            new_positions.push(positions[v]);
        }
    }
    report.unreferenced_vertices_removed = (0..n_read)
        .filter(|&v| merged_into[v] as usize == v && !keep[v])
        .count();
    report.vertex_map = (0..n_read)
        .map(|v| new_index[merged_into[v] as usize])
        .collect();
    let new_triangles = triangles
        .iter()
        .map(|t| t.map(|v| new_index[v as usize].expect("referenced vertices are kept")))
        .collect();
    let mesh = Mesh::checked(new_positions, new_triangles, at)?;
    Ok((mesh, report))
}

/// Whether a triangle has zero area up to rounding (or repeats a vertex).
fn is_degenerate(positions: &[Vec3], t: [u32; 3]) -> bool {
    if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
        return true;
    }
    let [a, b, c] = t.map(|v| positions[v as usize]);
    let (e1, e2) = (vec3::sub(b, a), vec3::sub(c, a));
    let area2 = vec3::norm(vec3::cross(e1, e2));
    area2 <= 8.0 * f64::EPSILON * vec3::norm(e1) * vec3::norm(e2)
}
