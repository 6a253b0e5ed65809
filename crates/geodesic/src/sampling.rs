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

    /// The cache identity of [`FarthestPointParams::sample_every_component`].
    pub fn every_component_key(&self) -> String {
        format!("every-component v1 {}", self.cache_key())
    }

    /// Samples of every component of `mesh`, for methods that compare point sets in space
    /// (farthest-point sampling reaches only the component of its first sample): each
    /// component gets its share of `n_samples` by its share of the area (largest remainders,
    /// ties to the larger component; at most its vertex count), and is sampled as
    /// [`FarthestPointParams::sample`] samples a mesh of its own, from the first sample where
    /// it lies in that component and from its lowest vertex otherwise. Mesh vertex indices,
    /// component by component (largest first). A mesh of one component gets exactly
    /// [`FarthestPointParams::sample`]'s samples.
    ///
    /// # Panics
    /// As [`FarthestPointParams::sample`].
    pub fn sample_every_component(&self, mesh: &Mesh) -> Vec<usize> {
        let components = mesh.connected_components();
        if components.len() == 1 {
            return self.sample(mesh).indices;
        }
        let mut members = vec![Vec::new(); components.len()];
        for (v, &c) in components.vertex_component.iter().enumerate() {
            members[c as usize].push(v);
        }
        let areas = mesh.component_areas(&components);
        let counts = shares(self.n_samples, &areas, &components.sizes);
        let mut samples = Vec::with_capacity(self.n_samples);
        for (c, vertices) in members.iter().enumerate().filter(|&(c, _)| counts[c] > 0) {
            let Some(part) = component_mesh(mesh, vertices) else {
                continue;
            };
            let first = match self.first {
                FirstSample::Vertex(v) => {
                    FirstSample::Vertex(vertices.binary_search(&v).unwrap_or(0))
                }
                seed => seed,
            };
            let params = Self {
                n_samples: counts[c],
                first,
                ..*self
            };
            samples.extend(params.sample(&part).indices.iter().map(|&v| vertices[v]));
        }
        samples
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

/// `n` split by `areas` (largest remainders, ties to the lower index), each at most its
/// component's vertex count `sizes`.
fn shares(n: usize, areas: &[f64], sizes: &[usize]) -> Vec<usize> {
    let total: f64 = areas.iter().sum();
    if total <= 0.0 {
        return vec![0; areas.len()];
    }
    let exact: Vec<f64> = areas.iter().map(|a| n as f64 * a / total).collect();
    let mut counts: Vec<usize> = exact.iter().map(|e| e.floor() as usize).collect();
    let mut order: Vec<usize> = (0..areas.len()).collect();
    order.sort_by(|&a, &b| {
        let (ra, rb) = (exact[a] - exact[a].floor(), exact[b] - exact[b].floor());
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    let left = n.saturating_sub(counts.iter().sum());
    for &c in order.iter().take(left) {
        counts[c] += 1;
    }
    for (count, &size) in counts.iter_mut().zip(sizes) {
        *count = (*count).min(size);
    }
    counts
}

/// The triangles of `mesh` on `vertices` (sorted, one component), renumbered in their order;
/// `None` for a component without triangles (a lone vertex).
fn component_mesh(mesh: &Mesh, vertices: &[usize]) -> Option<Mesh> {
    let local = |v: u32| vertices.binary_search(&(v as usize)).ok().map(|i| i as u32);
    let triangles: Vec<[u32; 3]> = mesh
        .triangles()
        .iter()
        .filter_map(|t| Some([local(t[0])?, local(t[1])?, local(t[2])?]))
        .collect();
    let positions = vertices.iter().map(|&v| mesh.position(v)).collect();
    Mesh::new(positions, triangles).ok()
}

#[cfg(test)]
mod tests {
    use super::{FarthestPointParams, shares};

    /// Two spheres of radii 1 and 2 (areas 1 : 4), apart: each gets its share of the samples,
    /// and one sphere alone gets exactly the plain sampling.
    #[test]
    fn every_component_is_sampled_by_its_area() {
        let small = mesh::primitives::icosphere(3, 1.0);
        let large = mesh::primitives::icosphere(3, 2.0);
        let offset = small.n_vertices() as u32;
        let mut positions = small.positions().to_vec();
        positions.extend(large.positions().iter().map(|p| [p[0] + 10.0, p[1], p[2]]));
        let mut triangles = small.triangles().to_vec();
        triangles.extend(large.triangles().iter().map(|t| t.map(|v| v + offset)));
        let both = mesh::Mesh::new(positions, triangles).unwrap();
        let params = FarthestPointParams {
            n_samples: 50,
            ..FarthestPointParams::default()
        };
        let samples = params.sample_every_component(&both);
        let on_small = samples.iter().filter(|&&v| v < offset as usize).count();
        assert_eq!((on_small, samples.len() - on_small), (10, 40));
        let mut distinct = samples.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), 50);
        assert_eq!(
            params.sample_every_component(&small),
            params.sample(&small).indices
        );
    }

    #[test]
    fn samples_are_shared_by_area_with_largest_remainders() {
        assert_eq!(shares(10, &[3.0, 1.0], &[100, 100]), vec![8, 2]);
        // 3.33, 3.33, 3.33: the one left goes to the first.
        assert_eq!(
            shares(10, &[1.0, 1.0, 1.0], &[100, 100, 100]),
            vec![4, 3, 3]
        );
        // A component smaller than its share keeps its vertices only.
        assert_eq!(shares(10, &[1.0, 1.0], &[100, 3]), vec![5, 3]);
        assert_eq!(shares(10, &[0.0, 0.0], &[5, 5]), vec![0, 0]);
        assert_eq!(shares(100, &[1.0, 1e-6], &[1000, 1000]), vec![100, 0]);
    }
}
