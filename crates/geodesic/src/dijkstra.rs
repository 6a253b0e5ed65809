//! Dijkstra's algorithm on the edge graph (Dijkstra 1959), single- and multi-source.

use std::collections::BinaryHeap;

use mesh::Mesh;

use crate::graph::EdgeGraph;
use crate::solver::{DistanceSolver, Entry, Stop};

/// Shortest paths along mesh edges. Exact on the graph; on the surface it overestimates the
/// geodesic distance, typically by a few percent, because paths zig-zag along edges.
#[derive(Debug, Clone)]
pub struct Dijkstra {
    graph: EdgeGraph,
}

/// Distances and the tree of shortest paths from a set of sources.
#[derive(Debug, Clone, PartialEq)]
pub struct ShortestPathTree {
    /// `n_vertices` distances (mesh units); `f64::INFINITY` where not reached.
    pub distances: Vec<f64>,
    /// The previous vertex on a shortest path, `None` at sources and unreached vertices.
    pub predecessors: Vec<Option<u32>>,
}

impl ShortestPathTree {
    /// The vertices of a shortest path from the nearest source to `target`, source first;
    /// `None` if `target` was not reached.
    pub fn path_to(&self, target: usize) -> Option<Vec<usize>> {
        if !self.distances[target].is_finite() {
            return None;
        }
        let mut path = vec![target];
        let mut v = target;
        while let Some(p) = self.predecessors[v] {
            v = p as usize;
            path.push(v);
        }
        path.reverse();
        Some(path)
    }
}

impl Dijkstra {
    /// A solver on the edges of `mesh`.
    pub fn new(mesh: &Mesh) -> Self {
        Self {
            graph: EdgeGraph::from_mesh(mesh),
        }
    }

    /// A solver on any weighted graph.
    pub fn on_graph(graph: EdgeGraph) -> Self {
        Self { graph }
    }

    /// The graph it runs on.
    pub fn graph(&self) -> &EdgeGraph {
        &self.graph
    }

    /// Distances and shortest-path tree from `sources`, stopping as `stop` says.
    ///
    /// # Panics
    /// If a source is out of range.
    pub fn shortest_paths(&self, sources: &[usize], stop: &Stop) -> ShortestPathTree {
        let n = self.graph.n_vertices();
        let mut distances = vec![f64::INFINITY; n];
        let mut predecessors = vec![None; n];
        self.run(sources, stop, &mut distances, Some(&mut predecessors), None);
        ShortestPathTree {
            distances,
            predecessors,
        }
    }

    /// The core loop: `distances` starts as an upper bound (infinity, or an existing field that
    /// is itself a graph distance) and is lowered. Only vertices whose value drops are expanded;
    /// they are appended to `lowered` if given.
    fn run(
        &self,
        sources: &[usize],
        stop: &Stop,
        distances: &mut [f64],
        mut predecessors: Option<&mut Vec<Option<u32>>>,
        mut lowered: Option<&mut Vec<usize>>,
    ) {
        let mut heap = BinaryHeap::new();
        for &s in sources {
            assert!(
                s < distances.len(),
                "source {s} out of range ({} vertices)",
                distances.len()
            );
            distances[s] = 0.0;
            if let Some(p) = predecessors.as_deref_mut() {
                p[s] = None;
            }
            heap.push(Entry {
                distance: 0.0,
                vertex: s as u32,
            });
        }
        let stops_early = stop.max_distance.is_finite() || !stop.targets.is_empty();
        let mut is_target = vec![
            false;
            if stop.targets.is_empty() {
                0
            } else {
                distances.len()
            }
        ];
        for &t in stop.targets {
            is_target[t] = true;
        }
        let mut targets_left = is_target.iter().filter(|&&f| f).count();
        let mut settled = vec![false; if stops_early { distances.len() } else { 0 }];
        while let Some(Entry { distance, vertex }) = heap.pop() {
            let v = vertex as usize;
            if distance > distances[v] {
                continue; // stale entry
            }
            if distance > stop.max_distance {
                break;
            }
            if stops_early {
                settled[v] = true;
            }
            if let Some(l) = lowered.as_deref_mut() {
                l.push(v);
            }
            if !is_target.is_empty() && is_target[v] {
                is_target[v] = false;
                targets_left -= 1;
                if targets_left == 0 {
                    break;
                }
            }
            for (u, w) in self.graph.neighbors(v) {
                let candidate = distance + w;
                if candidate < distances[u] {
                    distances[u] = candidate;
                    if let Some(p) = predecessors.as_deref_mut() {
                        p[u] = Some(vertex);
                    }
                    heap.push(Entry {
                        distance: candidate,
                        vertex: u as u32,
                    });
                }
            }
        }
        if stops_early {
            // Tentative values are only upper bounds: report them as not reached.
            for (v, d) in distances.iter_mut().enumerate() {
                if !settled[v] {
                    *d = f64::INFINITY;
                    if let Some(p) = predecessors.as_deref_mut() {
                        p[v] = None;
                    }
                }
            }
        }
    }
}

impl DistanceSolver for Dijkstra {
    fn n_vertices(&self) -> usize {
        self.graph.n_vertices()
    }

    fn distances(&self, sources: &[usize], stop: &Stop) -> Vec<f64> {
        let mut distances = vec![f64::INFINITY; self.graph.n_vertices()];
        self.run(sources, stop, &mut distances, None, None);
        distances
    }

    fn lower_field(&self, source: usize, field: &mut [f64], lowered: &mut Vec<usize>) {
        // Exact pruning: a graph-distance field is 1-Lipschitz along edges, so wherever the
        // distance from `source` beats the field, it beats it along the whole path there.
        self.run(&[source], &Stop::NEVER, field, None, Some(lowered));
    }
}
