//! Classical multidimensional scaling (Torgerson 1952; Borg and Groenen 2005): the points whose
//! Euclidean distances best match a distance matrix, from the top eigenpairs of the doubly
//! centred matrix of squared distances.

use faer::{Mat, Side};

use crate::error::EvalError;
use crate::matrix::DistanceMatrix;

/// An embedding of the shapes in `dimension` dimensions.
#[derive(Debug, Clone, PartialEq)]
pub struct MdsEmbedding {
    /// `n` points of `dimension` coordinates each.
    pub coordinates: Vec<Vec<f64>>,
    /// The eigenvalues used, largest first (negative ones are clipped to 0 in the coordinates).
    pub eigenvalues: Vec<f64>,
    /// The share of the positive spectrum that the embedding keeps, in [0, 1].
    pub explained: f64,
}

/// Classical MDS of a (symmetric) distance matrix into `dimension` dimensions. The matrix is read
/// as `(D + Dᵀ) / 2`, so an asymmetric one is symmetrised by the mean.
pub fn classical_mds(matrix: &DistanceMatrix, dimension: usize) -> Result<MdsEmbedding, EvalError> {
    let n = matrix.len();
    let sq = |i: usize, j: usize| {
        let d = 0.5 * (matrix.get(i, j) + matrix.get(j, i));
        d * d
    };
    let row_means: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| sq(i, j)).sum::<f64>() / n as f64)
        .collect();
    let grand_mean = row_means.iter().sum::<f64>() / n.max(1) as f64;
    // B = -1/2 J D² J with J the centring matrix.
    let b = Mat::<f64>::from_fn(n, n, |i, j| {
        -0.5 * (sq(i, j) - row_means[i] - row_means[j] + grand_mean)
    });
    let eigen = b
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EvalError::Eigensolver)?;
    let values = eigen.S().column_vector();
    let vectors = eigen.U();
    // faer returns eigenvalues in increasing order.
    let order: Vec<usize> = (0..n).rev().collect();
    let dimension = dimension.min(n);
    let eigenvalues: Vec<f64> = order.iter().take(dimension).map(|&k| values[k]).collect();
    let coordinates = (0..n)
        .map(|i| {
            order
                .iter()
                .take(dimension)
                .map(|&k| vectors[(i, k)] * values[k].max(0.0).sqrt())
                .collect()
        })
        .collect();
    let positive: f64 = (0..n).map(|k| values[k].max(0.0)).sum();
    let kept: f64 = eigenvalues.iter().map(|v| v.max(0.0)).sum();
    let explained = if positive > 0.0 { kept / positive } else { 1.0 };
    Ok(MdsEmbedding {
        coordinates,
        eigenvalues,
        explained,
    })
}
