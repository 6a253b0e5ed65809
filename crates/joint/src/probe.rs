//! The probe X̂: N points with the edges of their sample mesh (the connectivity E that the
//! deformation keeps, eq. 19) and the reference distances D_X̂.

use ndarray::Array2;

use crate::error::JointError;
use crate::path_tensor::{Graph, PathForest};
use mesh::vec3;

/// Where the probe's reference distances D_X̂ come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// Dijkstra on the probe's own edges with the undeformed lengths (default): the same
    /// approximation as D̂(Z), so d_int(X, X) = 0 exactly and only the deformation is measured.
    Graph,
    /// Given distances (`N × N`, mesh units), for example fast marching on the full surface (the
    /// paper's alternative in section 4): then d_int(X, X) is the metrication error of the graph.
    Given(Array2<f64>),
}

/// A probe prepared for fitting.
#[derive(Debug, Clone)]
pub struct Probe {
    positions: Vec<[f64; 3]>,
    edges: Vec<[u32; 2]>,
    triangles: Vec<[u32; 3]>,
    pub(crate) graph: Graph,
    /// D_X̂, `N × N` row by row.
    pub(crate) reference: Vec<f64>,
    /// D_X̂ at each edge's two ends (the local term of eq. 20).
    pub(crate) reference_edges: Vec<f64>,
    diameter: f64,
}

impl Probe {
    /// A probe of `positions` (N points, mesh units) with the edges of its sample mesh (pairs of
    /// point indices; self-loops carry no length and are dropped) and its `triangles` (kept for
    /// drawing the deformed probe; they may be empty). The edge graph must connect every point.
    pub fn new(
        positions: Vec<[f64; 3]>,
        edges: &[[u32; 2]],
        triangles: Vec<[u32; 3]>,
        reference: Reference,
    ) -> Result<Self, JointError> {
        let n = positions.len();
        if n < 2 {
            return Err(JointError::Empty("a probe needs at least two points"));
        }
        if let Some(index) = positions
            .iter()
            .position(|p| p.iter().any(|c| !c.is_finite()))
        {
            return Err(JointError::NotFinite {
                what: "probe point",
                index,
            });
        }
        let out_of_range = |what, index: Option<u32>| {
            index.map_or(Ok(()), |v| {
                Err(JointError::Index {
                    what,
                    index: v as usize,
                    n_points: n,
                })
            })
        };
        let beyond = |v: &u32| *v as usize >= n;
        out_of_range(
            "probe's edge list",
            edges.iter().flatten().copied().find(beyond),
        )?;
        out_of_range(
            "probe's triangles",
            triangles.iter().flatten().copied().find(beyond),
        )?;
        let edges: Vec<[u32; 2]> = edges.iter().copied().filter(|e| e[0] != e[1]).collect();
        let graph = Graph::new(n, &edges);
        let lengths = edge_lengths(&positions, &edges);
        let (forest, graph_distances) = PathForest::shortest(&graph, &lengths);
        if let Some((i, j)) = forest.unreached() {
            return Err(JointError::Disconnected { i, j });
        }
        let reference = match reference {
            Reference::Graph => graph_distances,
            Reference::Given(given) => {
                if given.dim() != (n, n) {
                    return Err(JointError::ReferenceShape {
                        points: n,
                        rows: given.nrows(),
                        cols: given.ncols(),
                    });
                }
                if let Some(index) = given.iter().position(|d| !d.is_finite()) {
                    return Err(JointError::NotFinite {
                        what: "reference distance (row-major index)",
                        index,
                    });
                }
                given.iter().copied().collect()
            }
        };
        let reference_edges = edges
            .iter()
            .map(|e| reference[e[0] as usize * n + e[1] as usize])
            .collect();
        let diameter = reference.iter().copied().fold(0.0, f64::max);
        Ok(Self {
            positions,
            edges,
            triangles,
            graph,
            reference,
            reference_edges,
            diameter,
        })
    }

    /// Points, N.
    pub fn n_points(&self) -> usize {
        self.positions.len()
    }

    /// The undeformed points X.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    /// The edges E (self-loops dropped).
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// The sample mesh's triangles.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// D_X̂(i, j), mesh units.
    pub fn reference(&self, i: usize, j: usize) -> f64 {
        self.reference[i * self.n_points() + j]
    }

    /// The largest reference distance (mesh units): the scale that makes d_int and d_ext
    /// dimensionless.
    pub fn diameter(&self) -> f64 {
        self.diameter
    }
}

/// `‖z_k − z_l‖` for every edge (eq. 21).
pub(crate) fn edge_lengths(points: &[[f64; 3]], edges: &[[u32; 2]]) -> Vec<f64> {
    edges
        .iter()
        .map(|e| vec3::distance(points[e[0] as usize], points[e[1] as usize]))
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A `k × k` grid of unit spacing in the plane z = 0, with both diagonals of every cell
    /// left out (4-neighbour edges) and triangles split along one diagonal.
    pub(crate) fn grid(k: usize) -> Probe {
        let mut positions = Vec::new();
        for y in 0..k {
            for x in 0..k {
                positions.push([x as f64, y as f64, 0.0]);
            }
        }
        let id = |x: usize, y: usize| (y * k + x) as u32;
        let mut edges = Vec::new();
        let mut triangles = Vec::new();
        for y in 0..k {
            for x in 0..k {
                if x + 1 < k {
                    edges.push([id(x, y), id(x + 1, y)]);
                }
                if y + 1 < k {
                    edges.push([id(x, y), id(x, y + 1)]);
                }
                if x + 1 < k && y + 1 < k {
                    triangles.push([id(x, y), id(x + 1, y), id(x + 1, y + 1)]);
                    triangles.push([id(x, y), id(x + 1, y + 1), id(x, y + 1)]);
                }
            }
        }
        Probe::new(positions, &edges, triangles, Reference::Graph).expect("a sound grid")
    }

    #[test]
    fn graph_reference_is_manhattan_on_a_grid() {
        let probe = grid(4);
        assert_eq!(probe.reference(0, 15), 6.0);
        assert_eq!(probe.diameter(), 6.0);
        assert_eq!(probe.reference(5, 5), 0.0);
    }

    #[test]
    fn bad_probes_are_refused_with_their_data() {
        let p = vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        let err = Probe::new(p.clone(), &[[0, 1]], vec![], Reference::Graph).unwrap_err();
        assert_eq!(err, JointError::Disconnected { i: 0, j: 2 });
        let err = Probe::new(p.clone(), &[[0, 1], [1, 7]], vec![], Reference::Graph).unwrap_err();
        assert!(err.to_string().contains("point 7"), "{err}");
        let mut nan = p.clone();
        nan[1][2] = f64::NAN;
        let err = Probe::new(nan, &[[0, 1], [1, 2]], vec![], Reference::Graph).unwrap_err();
        assert_eq!(
            err,
            JointError::NotFinite {
                what: "probe point",
                index: 1
            }
        );
        let wrong = Reference::Given(Array2::zeros((2, 2)));
        let err = Probe::new(p, &[[0, 1], [1, 2]], vec![], wrong).unwrap_err();
        assert!(err.to_string().contains("2×2"), "{err}");
    }
}
