//! The `Mesh` type: vertex positions and triangles with checked invariants, and its geometry.

use crate::error::{Location, MeshError};
use crate::vec3::{self, Vec3};

/// A triangle mesh: `n_vertices` positions and `n_triangles` triangles of vertex indices.
///
/// Invariants, checked by [`Mesh::new`]: at least one vertex and one triangle; every coordinate is
/// finite; every index is below `n_vertices`; no triangle uses a vertex twice. Nothing else is
/// assumed: a mesh may have boundaries, several components, non-manifold edges and vertices
/// (welded meshes have them), unreferenced vertices and zero-area triangles (the readers' repairs
/// remove the last two).
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundingBox {
    /// Smallest coordinates.
    pub min: Vec3,
    /// Largest coordinates.
    pub max: Vec3,
}

impl BoundingBox {
    /// The bounding box of `points` (inverted, infinite, for none).
    pub fn of(points: &[Vec3]) -> BoundingBox {
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for p in points {
            for k in 0..3 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        }
        BoundingBox { min, max }
    }

    /// The length of the box's diagonal.
    pub fn diagonal(&self) -> f64 {
        vec3::distance(self.min, self.max)
    }

    /// The centre of the box.
    pub fn center(&self) -> Vec3 {
        vec3::scale(vec3::add(self.min, self.max), 0.5)
    }
}

/// Vertex adjacency in compressed-row form: the neighbours of vertex `v` are
/// `neighbors[offsets[v]..offsets[v + 1]]`, sorted and without repeats.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Adjacency {
    /// `n_vertices + 1` offsets into `neighbors`.
    pub offsets: Vec<u32>,
    /// Concatenated neighbour lists.
    pub neighbors: Vec<u32>,
}

impl Adjacency {
    /// The neighbours of `vertex_idx`.
    pub fn of(&self, vertex_idx: usize) -> &[u32] {
        &self.neighbors[self.offsets[vertex_idx] as usize..self.offsets[vertex_idx + 1] as usize]
    }

    /// The number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.offsets.len() - 1
    }
}

/// The connected components of a mesh, as joined by its triangles.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Components {
    /// Component of each vertex, numbered from 0 by decreasing size (ties by smallest vertex).
    /// Vertices in no triangle form components of their own.
    pub vertex_component: Vec<u32>,
    /// Number of vertices in each component.
    pub sizes: Vec<usize>,
}

impl Components {
    /// How many components there are.
    pub fn len(&self) -> usize {
        self.sizes.len()
    }

    /// Whether there are none (never for a valid mesh).
    pub fn is_empty(&self) -> bool {
        self.sizes.is_empty()
    }
}

/// How edges are shared by triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EdgeCounts {
    /// All distinct undirected edges.
    pub n_edges: usize,
    /// Edges in exactly one triangle.
    pub n_boundary: usize,
    /// Edges in more than two triangles.
    pub n_nonmanifold: usize,
    /// Edges in two triangles that run along them the same way: the two triangles face
    /// opposite sides, so the mesh is not consistently oriented there.
    pub n_misoriented: usize,
}

impl EdgeCounts {
    /// The counts of any triangles (vertex indices, oriented by their order).
    pub fn of(triangles: &[[u32; 3]]) -> EdgeCounts {
        // Each triangle edge as [min, max] with whether the triangle runs along it upwards.
        let mut edges = Vec::with_capacity(3 * triangles.len());
        for &[a, b, c] in triangles {
            for (u, v) in [(a, b), (b, c), (c, a)] {
                edges.push(([u.min(v), u.max(v)], u < v));
            }
        }
        edges.sort_unstable();
        let mut counts = EdgeCounts::default();
        for run in edges.chunk_by(|a, b| a.0 == b.0) {
            counts.n_edges += 1;
            match run {
                [_] => counts.n_boundary += 1,
                [first, second] if first.1 == second.1 => counts.n_misoriented += 1,
                [_, _] => {}
                _ => counts.n_nonmanifold += 1,
            }
        }
        counts
    }
}

/// How to normalise a mesh's scale. Positions are scaled about the origin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScaleNormalization {
    /// Leave the mesh as it is.
    #[default]
    None,
    /// Scale so that the total surface area is 1.
    UnitArea,
    /// Scale so that the bounding-box diagonal is 1.
    UnitDiagonal,
}

impl Mesh {
    /// Builds a mesh after checking the invariants listed on [`Mesh`].
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        Self::checked(positions, triangles, &Location::default())
    }

    /// As [`Mesh::new`], naming `at` in errors.
    pub(crate) fn checked(
        positions: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        at: &Location,
    ) -> Result<Self, MeshError> {
        if positions.is_empty() {
            return Err(MeshError::Empty {
                at: at.clone(),
                what: "no vertices".into(),
            });
        }
        if triangles.is_empty() {
            return Err(MeshError::Empty {
                at: at.clone(),
                what: "no faces".into(),
            });
        }
        for (vertex_idx, p) in positions.iter().enumerate() {
            check_finite(*p, vertex_idx, at)?;
        }
        for (face_idx, t) in triangles.iter().enumerate() {
            check_face(t, face_idx, positions.len(), at)?;
        }
        Ok(Self {
            positions,
            triangles,
        })
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn n_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// `n_vertices` positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The position of one vertex.
    pub fn position(&self, vertex_idx: usize) -> Vec3 {
        self.positions[vertex_idx]
    }

    /// `n_triangles` triples of vertex indices.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The three corner positions of a triangle.
    pub fn triangle_corners(&self, face_idx: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[face_idx];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// `n_triangles` areas, in squared mesh units.
    pub fn face_areas(&self) -> Vec<f64> {
        (0..self.n_triangles())
            .map(|f| {
                let [a, b, c] = self.triangle_corners(f);
                0.5 * vec3::norm(vec3::triangle_area_vector(a, b, c))
            })
            .collect()
    }

    /// `n_triangles` unit normals by the right-hand rule (zero for zero-area triangles).
    pub fn face_normals(&self) -> Vec<Vec3> {
        (0..self.n_triangles())
            .map(|f| {
                let [a, b, c] = self.triangle_corners(f);
                vec3::normalized(vec3::triangle_area_vector(a, b, c))
            })
            .collect()
    }

    /// `n_vertices` unit normals: the area-weighted mean of the normals of the triangles around
    /// each vertex (zero for a vertex in no triangle of positive area).
    pub fn vertex_normals(&self) -> Vec<Vec3> {
        let mut normals = vec![[0.0; 3]; self.n_vertices()];
        for (f, t) in self.triangles.iter().enumerate() {
            let [a, b, c] = self.triangle_corners(f);
            let n = vec3::triangle_area_vector(a, b, c);
            for &v in t {
                normals[v as usize] = vec3::add(normals[v as usize], n);
            }
        }
        normals.into_iter().map(vec3::normalized).collect()
    }

    /// The total surface area, in squared mesh units.
    pub fn total_area(&self) -> f64 {
        self.face_areas().iter().sum()
    }

    /// The bounding box of all vertices.
    pub fn bounding_box(&self) -> BoundingBox {
        BoundingBox::of(&self.positions)
    }

    /// All distinct undirected edges `[a, b]` with `a < b`, sorted.
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut edges = self.directed_half_edges();
        edges.sort_unstable();
        edges.dedup();
        edges
    }

    /// Each triangle's three edges as `[min, max]`, unsorted and with repeats.
    fn directed_half_edges(&self) -> Vec<[u32; 2]> {
        let mut edges = Vec::with_capacity(3 * self.n_triangles());
        for &[a, b, c] in &self.triangles {
            for (u, v) in [(a, b), (b, c), (c, a)] {
                edges.push([u.min(v), u.max(v)]);
            }
        }
        edges
    }

    /// Counts of edges, boundary edges, non-manifold edges and misoriented edges.
    pub fn edge_counts(&self) -> EdgeCounts {
        EdgeCounts::of(&self.triangles)
    }

    /// The volume the triangles enclose, (1/6) Σ a · (b × c) over the triangles (a, b, c):
    /// positive when a closed, consistently oriented mesh's triangles face outwards, negative
    /// when they face inwards. For an open mesh it depends on where the origin is.
    pub fn signed_volume(&self) -> f64 {
        (0..self.n_triangles())
            .map(|f| {
                let [a, b, c] = self.triangle_corners(f);
                vec3::dot(a, vec3::cross(b, c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// The Euler characteristic V − E + F, counting only vertices that some triangle uses.
    pub fn euler_characteristic(&self) -> i64 {
        let mut used = vec![false; self.n_vertices()];
        for t in &self.triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        let n_used = used.iter().filter(|&&u| u).count() as i64;
        n_used - self.edge_counts().n_edges as i64 + self.n_triangles() as i64
    }

    /// The vertex adjacency through triangle edges.
    pub fn vertex_adjacency(&self) -> Adjacency {
        let n = self.n_vertices();
        let edges = self.edges();
        let mut degree = vec![0u32; n + 1];
        for &[a, b] in &edges {
            degree[a as usize + 1] += 1;
            degree[b as usize + 1] += 1;
        }
        for v in 0..n {
            degree[v + 1] += degree[v];
        }
        let offsets = degree;
        let mut fill = offsets.clone();
        let mut neighbors = vec![0u32; edges.len() * 2];
        for &[a, b] in &edges {
            neighbors[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            neighbors[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        for v in 0..n {
            neighbors[offsets[v] as usize..offsets[v + 1] as usize].sort_unstable();
        }
        Adjacency { offsets, neighbors }
    }

    /// The connected components of the vertices, joined through triangles.
    pub fn connected_components(&self) -> Components {
        let n = self.n_vertices();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        fn find(parent: &mut [u32], mut v: u32) -> u32 {
            while parent[v as usize] != v {
                let grand = parent[parent[v as usize] as usize];
                parent[v as usize] = grand;
                v = grand;
            }
            v
        }
        for &[a, b, c] in &self.triangles {
            for (u, v) in [(a, b), (a, c)] {
                let (ru, rv) = (find(&mut parent, u), find(&mut parent, v));
                if ru != rv {
                    let (lo, hi) = (ru.min(rv), ru.max(rv));
                    parent[hi as usize] = lo;
                }
            }
        }
        // Roots are the smallest vertex of each component.
        let roots: Vec<u32> = (0..n as u32).map(|v| find(&mut parent, v)).collect();
        let mut size_of_root = vec![0usize; n];
        for &r in &roots {
            size_of_root[r as usize] += 1;
        }
        let mut order: Vec<u32> = (0..n as u32).filter(|&v| roots[v as usize] == v).collect();
        order.sort_by_key(|&r| (std::cmp::Reverse(size_of_root[r as usize]), r));
        let mut label_of_root = vec![u32::MAX; n];
        for (label, &r) in order.iter().enumerate() {
            label_of_root[r as usize] = label as u32;
        }
        Components {
            vertex_component: roots.iter().map(|&r| label_of_root[r as usize]).collect(),
            sizes: order.iter().map(|&r| size_of_root[r as usize]).collect(),
        }
    }

    /// The area of each of `components` (this mesh's [`Mesh::connected_components`]), in
    /// their order.
    pub fn component_areas(&self, components: &Components) -> Vec<f64> {
        let mut areas = vec![0.0; components.len()];
        for (t, a) in self.triangles.iter().zip(self.face_areas()) {
            areas[components.vertex_component[t[0] as usize] as usize] += a;
        }
        areas
    }

    /// The mesh with every position multiplied by `factor` (about the origin).
    ///
    /// # Panics
    /// If `factor` is not finite and positive: that is a caller's bug, not bad input.
    pub fn scaled(&self, factor: f64) -> Mesh {
        assert!(
            factor.is_finite() && factor > 0.0,
            "scale factor must be finite and positive, got {factor}"
        );
        Mesh {
            positions: self
                .positions
                .iter()
                .map(|&p| vec3::scale(p, factor))
                .collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// The mesh scaled as `normalization` asks, with the factor that was applied.
    /// A mesh of zero area or zero extent is returned unscaled (factor 1).
    pub fn normalized(&self, normalization: ScaleNormalization) -> (Mesh, f64) {
        let size = match normalization {
            ScaleNormalization::None => 1.0,
            ScaleNormalization::UnitArea => self.total_area().sqrt(),
            ScaleNormalization::UnitDiagonal => self.bounding_box().diagonal(),
        };
        let factor = if size > 0.0 && size.is_finite() {
            1.0 / size
        } else {
            1.0
        };
        (self.scaled(factor), factor)
    }

    /// A mesh with the same triangles and new positions (one per vertex, all finite).
    pub fn with_positions(&self, positions: Vec<Vec3>) -> Result<Mesh, MeshError> {
        if positions.len() != self.n_vertices() {
            return Err(MeshError::CountMismatch {
                at: Location::default(),
                message: format!(
                    "{} positions given for a mesh of {} vertices",
                    positions.len(),
                    self.n_vertices()
                ),
            });
        }
        for (vertex_idx, p) in positions.iter().enumerate() {
            check_finite(*p, vertex_idx, &Location::default())?;
        }
        Ok(Mesh {
            positions,
            triangles: self.triangles.clone(),
        })
    }

    /// A mesh with the same positions and the given triangles appended to its own, checked as
    /// in [`Mesh::new`].
    pub fn with_extra_triangles(&self, extra: &[[u32; 3]]) -> Result<Mesh, MeshError> {
        let mut triangles = self.triangles.clone();
        triangles.extend_from_slice(extra);
        Mesh::new(self.positions.clone(), triangles)
    }
}

pub(crate) fn check_finite(p: Vec3, vertex_idx: usize, at: &Location) -> Result<(), MeshError> {
    if p.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(MeshError::NonFinite {
            at: at.clone(),
            vertex_idx,
            x: p[0],
            y: p[1],
            z: p[2],
        })
    }
}

/// Checks one face given as any list of indices: at least 3 corners, in range, no repeats.
pub(crate) fn check_face<I: Copy + Into<u64>>(
    corners: &[I],
    face_idx: usize,
    n_vertices: usize,
    at: &Location,
) -> Result<(), MeshError> {
    if corners.len() < 3 {
        return Err(MeshError::TooFewCorners {
            at: at.clone(),
            face_idx,
            n_corners: corners.len(),
        });
    }
    for (k, &c) in corners.iter().enumerate() {
        let c: u64 = c.into();
        if c >= n_vertices as u64 {
            return Err(MeshError::IndexOutOfRange {
                at: at.clone(),
                face_idx,
                vertex_idx: c as i64,
                n_vertices,
            });
        }
        if corners[..k].iter().any(|&d| d.into() == c) {
            return Err(MeshError::RepeatedVertex {
                at: at.clone(),
                face_idx,
                vertex_idx: c as usize,
            });
        }
    }
    Ok(())
}
