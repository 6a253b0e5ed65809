//! The distances between samples measured on their sample mesh X̂ itself, the paper's
//! `D_X̂` (Bronstein, Bronstein and Kimmel 2009, section 4: "the geodesic distances on X̂ are
//! approximated using the fast marching method … or the Dijkstra's algorithm, forming an
//! N × N matrix"), as an alternative to [`crate::sample_distance_matrix`] on the full surface.
//!
//! The sample mesh's triangles leave out a welded mesh's bridges (see [`crate::SampleMesh`]),
//! whose cells are joined by edges of the sample graph only. So paths may take every edge of
//! the sample graph that no triangle holds, at its Euclidean length, besides the triangles:
//! fast marching runs on the triangles, and the shortest paths through those extra edges are
//! composed from its fields (exact for paths that alternate between the two).

use std::collections::BTreeSet;

use mesh::vec3;
use ndarray::Array2;

use crate::dijkstra::Dijkstra;
use crate::error::GeodesicError;
use crate::graph::EdgeGraph;
use crate::matrix::{SampleDistances, sample_distance_matrix};
use crate::method::GeodesicMethod;
use crate::sample_mesh::SampleMesh;

/// `n_samples × n_samples` distances between the samples of `sample_mesh` along it, in mesh
/// units, by `method`: fast marching (either scheme) on its triangles joined by the sample
/// graph's other edges, or Dijkstra on the sample graph. Symmetric to the bit, zero on the
/// diagonal; `max_relative_asymmetry` is that of the fast-marching fields.
///
/// An error if the triangles do not make a mesh (two samples at one position), or if a sample
/// is unreachable from another (the distance would be infinite: GMDS needs a connected model).
pub fn sample_mesh_distances(
    sample_mesh: &SampleMesh,
    method: GeodesicMethod,
) -> Result<SampleDistances, GeodesicError> {
    let n = sample_mesh.n_samples();
    let vertices: Vec<usize> = (0..n).collect();
    let length = |[a, b]: [u32; 2]| {
        vec3::distance(
            sample_mesh.positions[a as usize],
            sample_mesh.positions[b as usize],
        )
    };
    let distances = if method == GeodesicMethod::Dijkstra {
        let edges: Vec<(u32, u32, f64)> = sample_mesh
            .edges
            .iter()
            .map(|&e| (e[0], e[1], length(e)))
            .collect();
        let solver = Dijkstra::on_graph(EdgeGraph::from_edges(n, &edges));
        sample_distance_matrix(&solver, &vertices)
    } else {
        let mesh = sample_mesh.to_mesh()?;
        let solver = method.solver(&mesh);
        let on_triangles = sample_distance_matrix(solver.as_ref(), &vertices);
        let in_triangles: BTreeSet<[u32; 2]> = mesh.edges().into_iter().collect();
        let extra: Vec<([u32; 2], f64)> = sample_mesh
            .edges
            .iter()
            .filter(|e| !in_triangles.contains(*e))
            .map(|&e| (e, length(e)))
            .collect();
        SampleDistances {
            values: through_edges(&on_triangles.values, &extra),
            max_relative_asymmetry: on_triangles.max_relative_asymmetry,
        }
    };
    let unreachable = distances
        .values
        .row(0)
        .iter()
        .filter(|d| !d.is_finite())
        .count();
    if unreachable > 0 {
        return Err(GeodesicError::Unreachable {
            unreachable,
            n_samples: n,
        });
    }
    Ok(distances)
}

/// The shortest paths of a symmetric distance matrix `d` when the edges `extra` (`[a, b]` at
/// length `w`) may be taken too: a path leaves `d` at an endpoint of an extra edge and joins it
/// again at another, so with `g` the shortest paths among the endpoints (Floyd–Warshall over
/// `d` and the extra edges), `d'(i, j) = min(d(i, j), min_{p, q} d(i, p) + g(p, q) + d(q, j))`.
/// `O(n² m)` for `m` endpoints; computed for `i ≤ j` and mirrored, so symmetric to the bit.
fn through_edges(d: &Array2<f64>, extra: &[([u32; 2], f64)]) -> Array2<f64> {
    if extra.is_empty() {
        return d.clone();
    }
    let ends: Vec<usize> = extra
        .iter()
        .flat_map(|(e, _)| [e[0] as usize, e[1] as usize])
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let m = ends.len();
    let slot = |v: u32| ends.binary_search(&(v as usize)).expect("an endpoint");
    let mut g = Array2::from_shape_fn((m, m), |(p, q)| d[(ends[p], ends[q])]);
    for &([a, b], w) in extra {
        let (p, q) = (slot(a), slot(b));
        g[(p, q)] = g[(p, q)].min(w);
        g[(q, p)] = g[(p, q)];
    }
    for k in 0..m {
        for p in 0..m {
            for q in 0..m {
                let via = g[(p, k)] + g[(k, q)];
                if via < g[(p, q)] {
                    g[(p, q)] = via;
                }
            }
        }
    }
    let n = d.nrows();
    // to_end[i][q]: the shortest way from i to endpoint q that may use the extra edges.
    let to_end = Array2::from_shape_fn((n, m), |(i, q)| {
        (0..m)
            .map(|p| d[(i, ends[p])] + g[(p, q)])
            .fold(f64::INFINITY, f64::min)
    });
    let mut out = d.clone();
    for i in 0..n {
        for j in i..n {
            let through = (0..m)
                .map(|q| to_end[(i, q)] + d[(ends[q], j)])
                .fold(f64::INFINITY, f64::min);
            if through < out[(i, j)] {
                out[(i, j)] = through;
                out[(j, i)] = through;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two unit segments 0–1 and 2–3, joined by an extra edge 1–2 of length 0.5: the composed
    /// distances are those of the path 0–1–2–3.
    #[test]
    fn paths_through_an_extra_edge_join_two_components() {
        let inf = f64::INFINITY;
        let d = ndarray::array![
            [0.0, 1.0, inf, inf],
            [1.0, 0.0, inf, inf],
            [inf, inf, 0.0, 1.0],
            [inf, inf, 1.0, 0.0],
        ];
        let out = through_edges(&d, &[([1, 2], 0.5)]);
        let path: [f64; 4] = [0.0, 1.0, 1.5, 2.5];
        for i in 0..4 {
            for j in 0..4 {
                assert_eq!(out[(i, j)], (path[i] - path[j]).abs(), "({i}, {j})");
            }
        }
    }

    /// A shortcut shorter than the path it skips is taken; a longer one changes nothing.
    #[test]
    fn an_extra_edge_is_taken_only_where_it_is_shorter() {
        let d = ndarray::array![[0.0, 1.0, 2.0], [1.0, 0.0, 1.0], [2.0, 1.0, 0.0]];
        let short = through_edges(&d, &[([0, 2], 1.5)]);
        assert_eq!(short[(0, 2)], 1.5);
        assert_eq!(short[(2, 0)], 1.5);
        assert_eq!(short[(0, 1)], 1.0);
        assert_eq!(through_edges(&d, &[([0, 2], 3.0)]), d);
    }
}
