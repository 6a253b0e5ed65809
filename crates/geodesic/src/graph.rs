//! The weighted edge graph of a mesh.

use mesh::{Mesh, vec3};

/// An undirected graph with non-negative edge weights in compressed-row form: the neighbours of
/// `v` are `targets[offsets[v]..offsets[v + 1]]` with the weights at the same places.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeGraph {
    offsets: Vec<u32>,
    targets: Vec<u32>,
    weights: Vec<f64>,
}

impl EdgeGraph {
    /// The edges of `mesh`, weighted by their Euclidean lengths (in mesh units).
    pub fn from_mesh(mesh: &Mesh) -> Self {
        let edges: Vec<(u32, u32, f64)> = mesh
            .edges()
            .iter()
            .map(|&[a, b]| {
                (
                    a,
                    b,
                    vec3::distance(mesh.position(a as usize), mesh.position(b as usize)),
                )
            })
            .collect();
        Self::from_edges(mesh.n_vertices(), &edges)
    }

    /// A graph on `n_vertices` vertices from undirected weighted edges `(a, b, w)`.
    ///
    /// # Panics
    /// If an endpoint is out of range or a weight is negative or NaN: callers build edges from
    /// checked meshes.
    pub fn from_edges(n_vertices: usize, edges: &[(u32, u32, f64)]) -> Self {
        let mut degree = vec![0u32; n_vertices + 1];
        for &(a, b, w) in edges {
            assert!(
                (a as usize) < n_vertices && (b as usize) < n_vertices,
                "edge ({a}, {b}) out of range"
            );
            assert!(w >= 0.0, "edge ({a}, {b}) has weight {w}");
            degree[a as usize + 1] += 1;
            degree[b as usize + 1] += 1;
        }
        for v in 0..n_vertices {
            degree[v + 1] += degree[v];
        }
        let offsets = degree;
        let mut fill = offsets.clone();
        let mut targets = vec![0u32; 2 * edges.len()];
        let mut weights = vec![0.0; 2 * edges.len()];
        for &(a, b, w) in edges {
            for (from, to) in [(a, b), (b, a)] {
                let slot = fill[from as usize] as usize;
                targets[slot] = to;
                weights[slot] = w;
                fill[from as usize] += 1;
            }
        }
        Self {
            offsets,
            targets,
            weights,
        }
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The neighbours of `vertex_idx` with the weights of the edges to them.
    pub fn neighbors(&self, vertex_idx: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let range = self.offsets[vertex_idx] as usize..self.offsets[vertex_idx + 1] as usize;
        self.targets[range.clone()]
            .iter()
            .zip(&self.weights[range])
            .map(|(&t, &w)| (t as usize, w))
    }
}
