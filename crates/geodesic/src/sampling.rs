//! Farthest-point sampling as every method of tisim uses it: how many samples, by which
//! geodesic solver, from which first sample, and the text that identifies the result in a
//! cache. Two methods with equal [`FarthestPointParams`] get the same samples, so their per-shape
//! work can be shared.

use mesh::Mesh;

use crate::farthest_point::{FarthestPointSamples, FirstSample, farthest_point_sampling};
use crate::method::GeodesicMethod;
use crate::sample_mesh::SampleMesh;

/// The parameters of a farthest-point sampling of a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FarthestPointParams {
    /// Samples asked for (fewer when the mesh's first component has fewer vertices).
    pub n_samples: usize,
    /// The geodesic solver whose distances choose the samples.
    pub geodesic: GeodesicMethod,
    /// The first sample.
    pub first: FirstSample,
}

impl Default for FarthestPointParams {
    /// 1000 samples (the paper's model size, section 5) by point-source fast marching, the first
    /// at vertex 0 (deterministic for a given mesh).
    fn default() -> Self {
        Self {
            n_samples: 1000,
            geodesic: GeodesicMethod::default(),
            first: FirstSample::Vertex(0),
        }
    }
}

impl FarthestPointParams {
    /// What the samples depend on besides the mesh, as text: part of every cache key of work
    /// done on them. The version moves when the sampling's results change.
    pub fn cache_key(&self) -> String {
        let first = match self.first {
            FirstSample::Vertex(v) => format!("vertex{v}"),
            FirstSample::Seed(seed) => format!("seed{seed}"),
        };
        format!(
            "farthest-point v3 n={} solver={} first={first}",
            self.n_samples,
            self.geodesic.name()
        )
    }

    /// The cache identity of the sample mesh of these samples.
    pub fn sample_mesh_key(&self) -> String {
        format!("sample-mesh v3 {}", self.cache_key())
    }

    /// The samples of `mesh`: at most `mesh.n_vertices()` of them.
    ///
    /// # Panics
    /// If `n_samples` is zero or the first vertex is out of range.
    pub fn sample(&self, mesh: &Mesh) -> FarthestPointSamples {
        let solver = self.geodesic.solver(mesh);
        farthest_point_sampling(
            solver.as_ref(),
            self.n_samples.min(mesh.n_vertices()),
            self.first,
        )
    }

    /// The samples' sample mesh (their Voronoi dual with triangles, [`SampleMesh`]).
    ///
    /// # Panics
    /// As [`FarthestPointParams::sample`].
    pub fn sample_mesh(&self, mesh: &Mesh) -> SampleMesh {
        let solver = self.geodesic.solver(mesh);
        SampleMesh::new(
            mesh,
            solver.as_ref(),
            self.n_samples.min(mesh.n_vertices()),
            self.first,
        )
    }
}
