//! Sample-to-sample geodesic distance matrices, one distance field per sample, in parallel.

use rayon::prelude::*;

use crate::solver::{DistanceSolver, Stop};

/// A symmetric matrix of geodesic distances between samples.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleDistances {
    /// Number of samples.
    pub n: usize,
    /// Row-major `n × n` distances (mesh units): symmetric, zero on the diagonal, infinite
    /// between samples on different components.
    pub values: Vec<f64>,
    /// The largest `|d(i, j) - d(j, i)| / max(d(i, j), d(j, i))` of the raw fields before
    /// symmetrisation: zero for Dijkstra, small for fast marching, whose fields are not
    /// exactly symmetric.
    pub max_relative_asymmetry: f64,
}

impl SampleDistances {
    /// The distance between samples `i` and `j`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.values[i * self.n + j]
    }

    /// Row `i`: the distances from sample `i` to every sample.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.n..(i + 1) * self.n]
    }
}

/// The geodesic distances between `samples` (vertices of the solver's mesh), each row from one
/// distance field on the full mesh, stopped once every sample is reached. Rows run in parallel
/// on rayon's pool. The raw matrix is symmetrised by the mean of `d(i, j)` and `d(j, i)`, and its
/// largest asymmetry is reported.
///
/// # Panics
/// If a sample is out of range.
pub fn sample_distance_matrix(solver: &dyn DistanceSolver, samples: &[usize]) -> SampleDistances {
    let n = samples.len();
    let rows: Vec<Vec<f64>> = samples
        .par_iter()
        .map(|&s| {
            let field = solver.distances(&[s], &Stop::at_targets(samples));
            samples.iter().map(|&t| field[t]).collect()
        })
        .collect();
    let mut values = vec![0.0; n * n];
    let mut max_relative_asymmetry = 0.0f64;
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (rows[i][j], rows[j][i]);
            let larger = a.max(b);
            let mean = if larger.is_finite() {
                if larger > 0.0 {
                    max_relative_asymmetry = max_relative_asymmetry.max((a - b).abs() / larger);
                }
                0.5 * (a + b)
            } else {
                f64::INFINITY
            };
            values[i * n + j] = mean;
            values[j * n + i] = mean;
        }
    }
    SampleDistances {
        n,
        values,
        max_relative_asymmetry,
    }
}
