//! Retrieval scores of the Princeton Shape Benchmark (Shilane, Min, Kazhdan and Funkhouser
//! 2004). Each shape queries all others, ranked by increasing distance (ties by index). With
//! `C` the number of *other* shapes of the query's class:
//! - nearest neighbour: the share of queries whose closest shape is of their class;
//! - first tier: the share of the `C` closest shapes that are of the class (recall at `C`);
//! - second tier: the same within the `2C` closest, divided by `C`;
//! - DCG: the discounted cumulative gain `G_1 + sum_{k>=2} G_k / log2(k)` with `G_k = 1` for a
//!   shape of the class, divided by its ideal value.
//!
//! Each is averaged over queries whose class has another member; a class of one is skipped.

use crate::matrix::DistanceMatrix;

/// Averages over queries, each in [0, 1] (1 is perfect).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RetrievalScores {
    /// Nearest-neighbour rate.
    pub nearest_neighbor: f64,
    /// First tier.
    pub first_tier: f64,
    /// Second tier.
    pub second_tier: f64,
    /// Normalised discounted cumulative gain.
    pub dcg: f64,
    /// Queries counted.
    pub n_queries: usize,
}

/// The retrieval scores of a distance matrix (rows are queries).
pub fn retrieval_scores(matrix: &DistanceMatrix) -> RetrievalScores {
    let n = matrix.len();
    let mut sums = [0.0; 4];
    let mut n_queries = 0;
    for q in 0..n {
        let class_size = (0..n)
            .filter(|&j| j != q && matrix.same_class(q, j))
            .count();
        if class_size == 0 {
            continue;
        }
        n_queries += 1;
        let mut ranked: Vec<usize> = (0..n).filter(|&j| j != q).collect();
        ranked.sort_by(|&a, &b| {
            matrix
                .get(q, a)
                .total_cmp(&matrix.get(q, b))
                .then(a.cmp(&b))
        });
        let relevant: Vec<bool> = ranked.iter().map(|&j| matrix.same_class(q, j)).collect();
        let hits_within = |k: usize| relevant.iter().take(k).filter(|&&r| r).count() as f64;
        let discount = |rank: usize| {
            if rank == 0 {
                1.0
            } else {
                1.0 / ((rank + 1) as f64).log2()
            }
        };
        let dcg: f64 = relevant
            .iter()
            .enumerate()
            .filter(|(_, r)| **r)
            .map(|(k, _)| discount(k))
            .sum();
        let ideal: f64 = (0..class_size).map(discount).sum();
        sums[0] += if relevant[0] { 1.0 } else { 0.0 };
        sums[1] += hits_within(class_size) / class_size as f64;
        sums[2] += hits_within(2 * class_size) / class_size as f64;
        sums[3] += dcg / ideal;
    }
    let mean = |s: f64| {
        if n_queries == 0 {
            f64::NAN
        } else {
            s / n_queries as f64
        }
    };
    RetrievalScores {
        nearest_neighbor: mean(sums[0]),
        first_tier: mean(sums[1]),
        second_tier: mean(sums[2]),
        dcg: mean(sums[3]),
        n_queries,
    }
}
