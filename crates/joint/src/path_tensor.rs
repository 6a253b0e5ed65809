//! Shortest paths on the probe's fixed connectivity and the path tensor of eqs. 22–26, kept as
//! one shortest-path tree per source instead of the fourth-order tensor 𝓘.
//!
//! For source `s` the tree lists the points in the order Dijkstra settled them (each after its
//! parent) with the edge to its parent. The global distances `D̂ = 𝓘 D` of eq. 22 are then one
//! pass down each tree (`d̂_sv = d̂_s,parent(v) + d_parent(v),v`), and the product with 𝓘 in
//! eq. 26 is one pass up it: an edge on the tree carries the summed weight of every point below
//! it, because exactly those paths from `s` use it.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The probe's edges as adjacency lists (compressed rows), each entry naming its edge.
#[derive(Debug, Clone)]
pub(crate) struct Graph {
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
    edge_of: Vec<u32>,
}

impl Graph {
    /// The graph of `edges` (pairs of point indices below `n_points`, no self-loops).
    pub(crate) fn new(n_points: usize, edges: &[[u32; 2]]) -> Self {
        let mut degree = vec![0u32; n_points + 1];
        for e in edges {
            degree[e[0] as usize + 1] += 1;
            degree[e[1] as usize + 1] += 1;
        }
        for v in 0..n_points {
            degree[v + 1] += degree[v];
        }
        let offsets = degree;
        let mut fill = offsets.clone();
        let mut neighbours = vec![0u32; 2 * edges.len()];
        let mut edge_of = vec![0u32; 2 * edges.len()];
        for (k, e) in edges.iter().enumerate() {
            for (a, b) in [(e[0], e[1]), (e[1], e[0])] {
                let slot = fill[a as usize] as usize;
                neighbours[slot] = b;
                edge_of[slot] = k as u32;
                fill[a as usize] += 1;
            }
        }
        Self {
            offsets,
            neighbours,
            edge_of,
        }
    }

    fn n_points(&self) -> usize {
        self.offsets.len() - 1
    }

    fn neighbours(&self, v: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let range = self.offsets[v] as usize..self.offsets[v + 1] as usize;
        range.map(|k| (self.neighbours[k] as usize, self.edge_of[k] as usize))
    }
}

/// No parent: the source itself, or a point the source does not reach.
const NONE: u32 = u32::MAX;

/// One shortest-path tree per source: the path tensor 𝓘 of eq. 22 without forming it.
///
/// Each tree is kept in settling order, every point by its position in that order: the passes
/// down and up a tree then read their rows front to back, with one indirection (the parent's
/// position) instead of two (the point, then its parent), and do the same arithmetic in the
/// same order as passes over points would.
#[derive(Debug, Clone)]
pub(crate) struct PathForest {
    n: usize,
    /// Row `s`: the points reached from `s` in settling order (`s` first).
    order: Vec<u32>,
    /// How many points each source reaches (the length of its row of `order`).
    reached: Vec<u32>,
    /// Row `s`: for the point at each position of `order`, its parent's position.
    parent_at: Vec<u32>,
    /// Row `s`: for the point at each position of `order`, the edge to its parent.
    edge_at: Vec<u32>,
}

#[derive(PartialEq)]
struct Entry(f64, u32);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // A max-heap of the negated order: the smallest distance first, ties by index.
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl PathForest {
    /// Dijkstra from every point with the edge `lengths`; the forest and the `n × n` distances
    /// (row by row; infinite where a point is not reached).
    pub(crate) fn shortest(graph: &Graph, lengths: &[f64]) -> (Self, Vec<f64>) {
        let n = graph.n_points();
        let mut forest = Self {
            n,
            order: vec![NONE; n * n],
            reached: vec![0; n],
            parent_at: vec![NONE; n * n],
            edge_at: vec![NONE; n * n],
        };
        let mut distances = vec![f64::INFINITY; n * n];
        let mut heap = BinaryHeap::new();
        // Per source: each point's position in the settling order (NONE until settled), and
        // its parent and the edge to it so far.
        let mut position = vec![NONE; n];
        let mut parent = vec![NONE; n];
        let mut parent_edge = vec![NONE; n];
        for s in 0..n {
            let row = s * n;
            position.fill(NONE);
            distances[row + s] = 0.0;
            heap.push(Entry(0.0, s as u32));
            let mut count = 0;
            while let Some(Entry(d, v)) = heap.pop() {
                let v = v as usize;
                if position[v] != NONE {
                    continue;
                }
                position[v] = count as u32;
                forest.order[row + count] = v as u32;
                if v != s {
                    forest.parent_at[row + count] = position[parent[v] as usize];
                    forest.edge_at[row + count] = parent_edge[v];
                }
                count += 1;
                for (w, e) in graph.neighbours(v) {
                    let candidate = d + lengths[e];
                    if position[w] == NONE && candidate < distances[row + w] {
                        distances[row + w] = candidate;
                        parent[w] = v as u32;
                        parent_edge[w] = e as u32;
                        heap.push(Entry(candidate, w as u32));
                    }
                }
            }
            forest.reached[s] = count as u32;
        }
        (forest, distances)
    }

    /// Whether every source reaches every point; otherwise a pair that is not connected.
    pub(crate) fn unreached(&self) -> Option<(usize, usize)> {
        let s = (0..self.n).find(|&s| self.reached[s] as usize != self.n)?;
        let row = &self.order[s * self.n..s * self.n + self.reached[s] as usize];
        let mut seen = vec![false; self.n];
        for &v in row {
            seen[v as usize] = true;
        }
        Some((s, seen.iter().position(|&r| !r).expect("one is missing")))
    }

    /// The positions `1..reached` of source `s`'s tree: each position, the point there, its
    /// parent's position and the edge to the parent.
    fn tree(&self, s: usize) -> impl DoubleEndedIterator<Item = [usize; 4]> + '_ {
        let row = s * self.n;
        (1..self.reached[s] as usize).map(move |k| {
            [
                k,
                self.order[row + k] as usize,
                self.parent_at[row + k] as usize,
                self.edge_at[row + k] as usize,
            ]
        })
    }

    /// The global intrinsic term with 𝓘 fixed, one row at a time so that each stays in cache:
    /// the fixed paths' lengths `D̂ = 𝓘 D` with the edge `lengths` (eq. 22), the sum of the
    /// squared residuals `(d̂_ij − r_ij)²` against `reference` (`n × n`, row by row), returned,
    /// and `Σ_ij w_ij 𝓘_ijkl` with `w = scale (d̂ − r)` added to `out` (eq. 26, one entry per
    /// edge). The same arithmetic in the same order as [`PathForest::path_lengths`], a sum over
    /// the residuals row by row and [`PathForest::edge_weights`], so the same bits, without
    /// their `n × n` intermediates. Every source must reach every point (a probe's graph is
    /// connected).
    pub(crate) fn residuals(
        &self,
        lengths: &[f64],
        reference: &[f64],
        scale: f64,
        scratch: &mut [Vec<f64>; 2],
        out: &mut [f64],
    ) -> f64 {
        let n = self.n;
        let [by_position, by_point] = scratch;
        by_position.resize(n, 0.0);
        by_point.resize(n, 0.0);
        let mut sum = 0.0;
        for s in 0..n {
            let row = s * n;
            debug_assert_eq!(self.reached[s] as usize, n, "a connected graph");
            by_position[0] = 0.0;
            by_point[s] = 0.0;
            for [k, v, parent, edge] in self.tree(s) {
                let length = by_position[parent] + lengths[edge];
                by_position[k] = length;
                by_point[v] = length;
            }
            for (d, r) in by_point.iter_mut().zip(&reference[row..row + n]) {
                let residual = *d - r;
                sum += residual * residual;
                *d = scale * residual;
            }
            let order = &self.order[row..row + n];
            for (below, &v) in by_position.iter_mut().zip(order) {
                *below = by_point[v as usize];
            }
            for [k, _, parent, edge] in self.tree(s).rev() {
                let below = by_position[k];
                out[edge] += below;
                by_position[parent] += below;
            }
        }
        sum
    }

    /// `D̂ = 𝓘 D` (eq. 22): the lengths of the forest's fixed paths with the edge `lengths`,
    /// into `out` (`n × n`, row by row). `scratch` holds `n` values. [`PathForest::residuals`]'s
    /// first step on its own (its test's oracle).
    #[cfg(test)]
    pub(crate) fn path_lengths(&self, lengths: &[f64], scratch: &mut Vec<f64>, out: &mut [f64]) {
        let n = self.n;
        scratch.resize(n, 0.0);
        for s in 0..n {
            let row = s * n;
            // By position: the length of the path to the point settled there.
            scratch[0] = 0.0;
            out[row + s] = 0.0;
            for [k, v, parent, edge] in self.tree(s) {
                let length = scratch[parent] + lengths[edge];
                scratch[k] = length;
                out[row + v] = length;
            }
        }
    }

    /// `Σ_ij w_ij 𝓘_ijkl` for every edge kl (eq. 26 contracted with the weights `w`, `n × n`
    /// row by row), added to `out` (one entry per edge). `scratch` holds `n` values.
    /// [`PathForest::residuals`]'s last step on its own (its test's oracle).
    #[cfg(test)]
    pub(crate) fn edge_weights(&self, weights: &[f64], scratch: &mut Vec<f64>, out: &mut [f64]) {
        let n = self.n;
        scratch.resize(n, 0.0);
        for s in 0..n {
            let row = s * n;
            // By position: the summed weight of the point settled there and every point below.
            let order = &self.order[row..row + self.reached[s] as usize];
            for (k, &v) in order.iter().enumerate() {
                scratch[k] = weights[row + v as usize];
            }
            for [k, _, parent, edge] in self.tree(s).rev() {
                let below = scratch[k];
                out[edge] += below;
                scratch[parent] += below;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4-cycle with a chord: 0-1-2-3-0 and 0-2.
    fn graph() -> (Graph, Vec<f64>) {
        let edges = [[0, 1], [1, 2], [2, 3], [0, 3], [0, 2]];
        (Graph::new(4, &edges), vec![1.0, 1.0, 1.0, 1.0, 1.5])
    }

    #[test]
    fn shortest_paths_and_fixed_path_lengths_agree() {
        let (g, lengths) = graph();
        let (forest, d) = PathForest::shortest(&g, &lengths);
        assert_eq!(forest.unreached(), None);
        assert_eq!(d[2], 1.5);
        assert_eq!(d[4 + 3], 2.0);
        let mut again = vec![0.0; 16];
        forest.path_lengths(&lengths, &mut Vec::new(), &mut again);
        assert_eq!(again, d);
        // Longer chord: the fixed paths keep it although a shorter path exists now.
        let mut longer = lengths.clone();
        longer[4] = 2.5;
        forest.path_lengths(&longer, &mut Vec::new(), &mut again);
        assert_eq!(again[2], 2.5);
    }

    #[test]
    fn edge_weights_count_the_paths_through_each_edge() {
        let (g, lengths) = graph();
        let (forest, _) = PathForest::shortest(&g, &lengths);
        let mut counts = vec![0.0; 5];
        forest.edge_weights(&[1.0; 16], &mut Vec::new(), &mut counts);
        // Slow oracle: walk every path back to its source.
        let mut oracle = vec![0.0; 5];
        for s in 0..4 {
            let row = &forest.order[4 * s..4 * s + 4];
            let position = |v: usize| row.iter().position(|&w| w as usize == v).unwrap();
            for t in 0..4 {
                let mut at = position(t);
                while row[at] as usize != s {
                    oracle[forest.edge_at[4 * s + at] as usize] += 1.0;
                    at = forest.parent_at[4 * s + at] as usize;
                }
            }
        }
        assert_eq!(counts, oracle);
        // Five one-edge pairs and one two-edge pair (1–3), both ways.
        assert_eq!(counts.iter().sum::<f64>(), 14.0);
    }

    /// The fused pass against its three steps one after another, to the bit, on random
    /// connected graphs with random lengths.
    #[test]
    fn residuals_are_the_three_steps_to_the_bit() {
        let mut rng = mesh::SplitMix64::new(5);
        for _ in 0..20 {
            let n = 2 + rng.below(30);
            // A path through every point (connected), and random chords.
            let mut edges: Vec<[u32; 2]> = (1..n as u32).map(|v| [v - 1, v]).collect();
            for _ in 0..rng.below(3 * n) {
                let (a, b) = (rng.below(n) as u32, rng.below(n) as u32);
                if a != b {
                    edges.push([a, b]);
                }
            }
            let graph = Graph::new(n, &edges);
            let lengths: Vec<f64> = edges.iter().map(|_| 0.1 + rng.next_f64()).collect();
            let (forest, _) = PathForest::shortest(&graph, &lengths);
            let moved: Vec<f64> = lengths.iter().map(|l| l * (0.5 + rng.next_f64())).collect();
            let reference: Vec<f64> = (0..n * n).map(|_| 3.0 * rng.next_f64()).collect();
            let scale = 0.37;
            let mut distances = vec![0.0; n * n];
            forest.path_lengths(&moved, &mut Vec::new(), &mut distances);
            let mut sum = 0.0;
            let weights: Vec<f64> = distances
                .iter()
                .zip(&reference)
                .map(|(d, r)| {
                    sum += (d - r) * (d - r);
                    scale * (d - r)
                })
                .collect();
            let mut expected = vec![0.0; edges.len()];
            forest.edge_weights(&weights, &mut Vec::new(), &mut expected);
            let mut got = vec![0.0; edges.len()];
            let fused =
                forest.residuals(&moved, &reference, scale, &mut Default::default(), &mut got);
            assert_eq!(fused.to_bits(), sum.to_bits());
            assert_eq!(got, expected);
        }
    }

    #[test]
    fn disconnected_points_are_named() {
        let g = Graph::new(3, &[[0, 1]]);
        let (forest, d) = PathForest::shortest(&g, &[1.0]);
        assert_eq!(forest.unreached(), Some((0, 2)));
        assert!(d[2].is_infinite());
    }
}
