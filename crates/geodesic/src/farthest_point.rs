//! Farthest point sampling (Hochbaum and Shmoys 1985; Gonzalez 1985): each new sample is the
//! vertex farthest from all samples so far, which yields an r-covering whose radius is within a
//! factor of two of the best possible for that many points.

use mesh::SplitMix64;

use crate::solver::DistanceSolver;

/// How the first sample is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FirstSample {
    /// This vertex.
    Vertex(usize),
    /// A vertex drawn uniformly with this seed.
    Seed(u64),
}

/// The result of farthest point sampling.
#[derive(Debug, Clone, PartialEq)]
pub struct FarthestPointSamples {
    /// Sample vertex indices, in the order chosen.
    pub indices: Vec<usize>,
    /// `covering_radii[k]`: the largest distance from any reachable vertex to the first `k + 1`
    /// samples (mesh units). Never increases with `k`.
    pub covering_radii: Vec<f64>,
    /// Each vertex's distance to its nearest sample (mesh units); infinite on components that
    /// hold no sample.
    pub distance_to_samples: Vec<f64>,
    /// Each vertex's nearest sample, as a position in `indices` (its Voronoi cell): the sample
    /// whose front last lowered the vertex's distance. Where fast-marching fronts combine on a
    /// cell border this is one of the samples whose fronts met there. [`NO_SAMPLE`] on
    /// components that hold no sample.
    pub nearest_sample: Vec<u32>,
}

/// [`FarthestPointSamples::nearest_sample`] of a vertex no sample reaches.
pub const NO_SAMPLE: u32 = u32::MAX;

impl FarthestPointSamples {
    /// The covering radius r of all samples.
    pub fn covering_radius(&self) -> f64 {
        *self.covering_radii.last().expect("at least one sample")
    }
}

/// Chooses `n_samples` vertices by farthest point sampling with `solver`'s distances.
///
/// Unreachable vertices (other components) are never chosen after the first sample: the
/// covering radius is that of the first sample's component. Asking for more samples than that
/// component has vertices returns all of them.
///
/// # Panics
/// If `n_samples` is zero or the first vertex is out of range.
pub fn farthest_point_sampling(
    solver: &dyn DistanceSolver,
    n_samples: usize,
    first: FirstSample,
) -> FarthestPointSamples {
    assert!(
        n_samples > 0,
        "farthest point sampling needs at least one sample"
    );
    let n = solver.n_vertices();
    let first = match first {
        FirstSample::Vertex(v) => v,
        FirstSample::Seed(seed) => SplitMix64::new(seed).below(n),
    };
    assert!(
        first < n,
        "first sample {first} out of range ({n} vertices)"
    );
    let mut field = vec![f64::INFINITY; n];
    let mut nearest_sample = vec![NO_SAMPLE; n];
    let mut lowered = Vec::new();
    let mut indices = Vec::with_capacity(n_samples);
    let mut covering_radii = Vec::with_capacity(n_samples);
    let mut next = first;
    loop {
        lowered.clear();
        solver.lower_field(next, &mut field, &mut lowered);
        for &v in &lowered {
            nearest_sample[v] = indices.len() as u32;
        }
        indices.push(next);
        // The farthest reachable vertex; ties go to the smallest index, for determinism.
        let (far, radius) = field
            .iter()
            .enumerate()
            .filter(|(_, d)| d.is_finite())
            .fold(
                (next, 0.0),
                |best, (v, &d)| if d > best.1 { (v, d) } else { best },
            );
        covering_radii.push(radius);
        if indices.len() == n_samples || radius == 0.0 {
            break;
        }
        next = far;
    }
    FarthestPointSamples {
        indices,
        covering_radii,
        distance_to_samples: field,
        nearest_sample,
    }
}
