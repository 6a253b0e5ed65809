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
#[derive(Debug, Clone)]
pub(crate) struct PathForest {
    n: usize,
    /// Row `s`: the points reached from `s` in settling order (`s` first).
    order: Vec<u32>,
    /// How many points each source reaches (the length of its row of `order`).
    reached: Vec<u32>,
    /// Row `s`: each point's parent on the tree of `s`.
    parent: Vec<u32>,
    /// Row `s`: the edge from each point to its parent.
    parent_edge: Vec<u32>,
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
            parent: vec![NONE; n * n],
            parent_edge: vec![NONE; n * n],
        };
        let mut distances = vec![f64::INFINITY; n * n];
        let mut heap = BinaryHeap::new();
        let mut settled = vec![false; n];
        for s in 0..n {
            let row = s * n;
            settled.fill(false);
            distances[row + s] = 0.0;
            heap.push(Entry(0.0, s as u32));
            let mut count = 0;
            while let Some(Entry(d, v)) = heap.pop() {
                let v = v as usize;
                if settled[v] {
                    continue;
                }
                settled[v] = true;
                forest.order[row + count] = v as u32;
                count += 1;
                for (w, e) in graph.neighbours(v) {
                    let candidate = d + lengths[e];
                    if !settled[w] && candidate < distances[row + w] {
                        distances[row + w] = candidate;
                        forest.parent[row + w] = v as u32;
                        forest.parent_edge[row + w] = e as u32;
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

    /// `D̂ = 𝓘 D` (eq. 22): the lengths of the forest's fixed paths with the edge `lengths`,
    /// into `out` (`n × n`, row by row).
    pub(crate) fn path_lengths(&self, lengths: &[f64], out: &mut [f64]) {
        let n = self.n;
        for s in 0..n {
            let row = s * n;
            let order = &self.order[row..row + self.reached[s] as usize];
            out[row + s] = 0.0;
            for &v in &order[1..] {
                let v = v as usize;
                let parent = self.parent[row + v] as usize;
                out[row + v] = out[row + parent] + lengths[self.parent_edge[row + v] as usize];
            }
        }
    }

    /// `Σ_ij w_ij 𝓘_ijkl` for every edge kl (eq. 26 contracted with the weights `w`, `n × n`
    /// row by row), added to `out` (one entry per edge). `scratch` holds `n` values.
    pub(crate) fn edge_weights(&self, weights: &[f64], scratch: &mut Vec<f64>, out: &mut [f64]) {
        let n = self.n;
        scratch.resize(n, 0.0);
        for s in 0..n {
            let row = s * n;
            let order = &self.order[row..row + self.reached[s] as usize];
            for &v in order {
                scratch[v as usize] = weights[row + v as usize];
            }
            for &v in order[1..].iter().rev() {
                let v = v as usize;
                let below = scratch[v];
                out[self.parent_edge[row + v] as usize] += below;
                scratch[self.parent[row + v] as usize] += below;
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
        forest.path_lengths(&lengths, &mut again);
        assert_eq!(again, d);
        // Longer chord: the fixed paths keep it although a shorter path exists now.
        let mut longer = lengths.clone();
        longer[4] = 2.5;
        forest.path_lengths(&longer, &mut again);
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
            for t in 0..4 {
                let mut v = t;
                while v != s {
                    oracle[forest.parent_edge[s * 4 + v] as usize] += 1.0;
                    v = forest.parent[s * 4 + v] as usize;
                }
            }
        }
        assert_eq!(counts, oracle);
        // Five one-edge pairs and one two-edge pair (1–3), both ways.
        assert_eq!(counts.iter().sum::<f64>(), 14.0);
    }

    #[test]
    fn disconnected_points_are_named() {
        let g = Graph::new(3, &[[0, 1]]);
        let (forest, d) = PathForest::shortest(&g, &[1.0]);
        assert_eq!(forest.unreached(), Some((0, 2)));
        assert!(d[2].is_infinite());
    }
}
