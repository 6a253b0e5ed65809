//! Sample-to-sample geodesic distance matrices, one distance field per sample, in parallel.

use ndarray::{Array2, ArrayView1};
use rayon::prelude::*;

use crate::solver::{DistanceSolver, Stop};

/// A symmetric matrix of geodesic distances between samples.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleDistances {
    /// `n_samples × n_samples` distances (mesh units): symmetric, zero on the diagonal,
    /// infinite between samples on different components.
    pub values: Array2<f64>,
    /// The largest `|d(i, j) - d(j, i)| / max(d(i, j), d(j, i))` of the raw fields before
    /// symmetrisation: zero for Dijkstra, small for fast marching, whose fields are not
    /// exactly symmetric.
    pub max_relative_asymmetry: f64,
}

impl SampleDistances {
    /// Number of samples.
    pub fn n_samples(&self) -> usize {
        self.values.nrows()
    }

    /// The distance between samples `i` and `j`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.values[[i, j]]
    }

    /// Row `i`: the distances from sample `i` to every sample.
    pub fn row(&self, i: usize) -> ArrayView1<'_, f64> {
        self.values.row(i)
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
    let mut values = Array2::zeros((n, n));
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
            values[[i, j]] = mean;
            values[[j, i]] = mean;
        }
    }
    SampleDistances {
        values,
        max_relative_asymmetry,
    }
}
