//! Welding: the topological noise of the paper's Fig. 9 ("welding the shapes at a set of
//! points", Bronstein, Bronstein and Kimmel 2009, section 5).
//!
//! A weld joins two places that are close in space but far apart along the surface, such as a
//! hand resting near a thigh, so that geodesics can cross there while the surface stays where
//! it was. Each weld here is a *bridge*: two triangles spanning the gap between an edge at one
//! end and an edge at the other, on the mesh's existing vertices. No vertex is moved, added or
//! removed, so the extrinsic geometry (every vertex position, hence ICP's view) is unchanged and
//! the added area is tiny (about gap × edge length); the edges of the bridge become
//! non-manifold (three triangles), which Dijkstra and fast marching handle like any other
//! triangle.
//!
//! Pairs are chosen automatically (closest facing pairs first, see [`WeldParams`]) or given
//! explicitly.

use kiddo::{ImmutableKdTree, SquaredEuclidean};

use geodesic::{DistanceSolver, GeodesicMethod, Stop};
use mesh::{Mesh, vec3};

/// How to weld. Lengths are relative to the shape's size, the square root of its surface area.
#[derive(Debug, Clone, PartialEq)]
pub struct WeldParams {
    /// How many welds to make when choosing pairs automatically.
    pub n_welds: usize,
    /// Largest Euclidean gap between the two welded vertices (relative to size).
    pub max_gap: f64,
    /// Smallest geodesic distance between them before welding (relative to size).
    pub min_geodesic: f64,
    /// Smallest Euclidean distance between the ends of two different welds (relative to size).
    pub min_separation: f64,
    /// Explicit vertex pairs to weld; when non-empty, no pairs are searched for.
    pub pairs: Vec<(usize, usize)>,
    /// The geodesic distances of the search and of the report.
    pub geodesic: GeodesicMethod,
}

impl Default for WeldParams {
    fn default() -> Self {
        Self {
            n_welds: 2,
            max_gap: 0.04,
            min_geodesic: 0.3,
            min_separation: 0.15,
            pairs: Vec::new(),
            geodesic: GeodesicMethod::default(),
        }
    }
}

/// One weld.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeldPair {
    /// One welded vertex.
    pub a: usize,
    /// The other.
    pub b: usize,
    /// Their Euclidean distance (mesh units).
    pub gap: f64,
    /// Their geodesic distance before welding (by `WeldParams::geodesic`; mesh units).
    pub geodesic_before: f64,
    /// Their geodesic distance after welding (same solver).
    pub geodesic_after: f64,
}

/// What welding did.
#[derive(Debug, Clone, PartialEq)]
pub struct WeldReport {
    /// The welds made, closest first (for automatic search).
    pub pairs: Vec<WeldPair>,
    /// How many welds were asked for.
    pub requested: usize,
    /// The shape's size, the square root of its area before welding (mesh units).
    pub size: f64,
    /// Triangles added (two per weld).
    pub triangles_added: usize,
    /// Candidate pairs whose geodesic distance was checked during the search.
    pub candidates_checked: usize,
}

impl WeldReport {
    /// Whether as many welds were made as were asked for.
    pub fn is_complete(&self) -> bool {
        self.pairs.len() == self.requested
    }
}

/// Why welding failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WeldError {
    /// An explicit pair names a vertex that does not exist.
    #[error("weld pair ({a}, {b}) names a vertex beyond the mesh's {n_vertices} vertices")]
    VertexOutOfRange {
        /// First vertex.
        a: usize,
        /// Second vertex.
        b: usize,
        /// How many there are.
        n_vertices: usize,
    },
    /// An explicit pair joins a vertex to itself, or a vertex in no triangle.
    #[error("weld pair ({a}, {b}) cannot be bridged: {reason}")]
    Unbridgeable {
        /// First vertex.
        a: usize,
        /// Second vertex.
        b: usize,
        /// Why.
        reason: String,
    },
    /// A "welded variant" whose vertices are not the original's.
    #[error(
        "the welded mesh has {welded} vertices but the original has {original}: not a welded variant"
    )]
    NotAVariant {
        /// The original's vertex count.
        original: usize,
        /// The other mesh's.
        welded: usize,
    },
    /// A parameter is out of its range.
    #[error("weld parameter {name} = {value} is out of range: {expected}")]
    BadParameter {
        /// Which parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
}

/// The most geodesic checks the automatic search makes before it settles for fewer welds.
const MAX_CANDIDATE_CHECKS: usize = 400;

/// Welds `mesh` as `params` asks. Returns the welded mesh (same vertices, a bridge of two more
/// triangles per weld) and a report. The automatic search may find fewer pairs than asked for
/// (see [`WeldReport::is_complete`]); explicit pairs are all welded or the call fails.
pub fn weld(mesh: &Mesh, params: &WeldParams) -> Result<(Mesh, WeldReport), WeldError> {
    check_params(params)?;
    let size = mesh.total_area().sqrt();
    let solver = params.geodesic.solver(mesh);
    let adjacency = mesh.vertex_adjacency();
    let (chosen, candidates_checked) = if params.pairs.is_empty() {
        find_pairs(mesh, solver.as_ref(), params, size)
    } else {
        check_pairs(mesh, &adjacency, &params.pairs)?;
        (params.pairs.clone(), 0)
    };
    let (welded, triangles_added) = bridged(mesh, &adjacency, &chosen)?;
    let welded_solver = params.geodesic.solver(&welded);
    let pairs = chosen
        .iter()
        .map(|&(a, b)| WeldPair {
            a,
            b,
            gap: vec3::distance(mesh.position(a), mesh.position(b)),
            geodesic_before: solver.distance(a, b),
            geodesic_after: welded_solver.distance(a, b),
        })
        .collect();
    let report = WeldReport {
        pairs,
        requested: if params.pairs.is_empty() {
            params.n_welds
        } else {
            params.pairs.len()
        },
        size,
        triangles_added,
        candidates_checked,
    };
    Ok((welded, report))
}

/// The mesh [`weld`] makes for explicit `pairs` (checked alike), without measuring them: for
/// pairs found and reported before.
pub fn weld_pairs(mesh: &Mesh, pairs: &[(usize, usize)]) -> Result<Mesh, WeldError> {
    let adjacency = mesh.vertex_adjacency();
    check_pairs(mesh, &adjacency, pairs)?;
    Ok(bridged(mesh, &adjacency, pairs)?.0)
}

/// Explicit pairs must join two distinct vertices of the mesh, each in some triangle.
fn check_pairs(
    mesh: &Mesh,
    adjacency: &mesh::Adjacency,
    pairs: &[(usize, usize)],
) -> Result<(), WeldError> {
    for &(a, b) in pairs {
        if a >= mesh.n_vertices() || b >= mesh.n_vertices() {
            return Err(WeldError::VertexOutOfRange {
                a,
                b,
                n_vertices: mesh.n_vertices(),
            });
        }
        let reason = if a == b {
            Some("a vertex cannot be welded to itself")
        } else if adjacency.of(a).is_empty() || adjacency.of(b).is_empty() {
            Some("one of the vertices is in no triangle")
        } else {
            None
        };
        if let Some(reason) = reason {
            return Err(WeldError::Unbridgeable {
                a,
                b,
                reason: reason.into(),
            });
        }
    }
    Ok(())
}

/// `mesh` with a bridge of two triangles per pair, and how many triangles were added.
fn bridged(
    mesh: &Mesh,
    adjacency: &mesh::Adjacency,
    pairs: &[(usize, usize)],
) -> Result<(Mesh, usize), WeldError> {
    let mut bridges: Vec<[u32; 3]> = Vec::with_capacity(2 * pairs.len());
    for &(a, b) in pairs {
        let quad = bridge(mesh, adjacency, a, b).ok_or_else(|| WeldError::Unbridgeable {
            a,
            b,
            reason: "no pair of neighbouring edges spans the gap".into(),
        })?;
        bridges.extend(quad);
    }
    let welded = mesh
        .with_extra_triangles(&bridges)
        .expect("bridges use existing, distinct vertices");
    Ok((welded, bridges.len()))
}

fn check_params(params: &WeldParams) -> Result<(), WeldError> {
    for (name, value) in [
        ("max_gap", params.max_gap),
        ("min_geodesic", params.min_geodesic),
        ("min_separation", params.min_separation),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(WeldError::BadParameter {
                name,
                value,
                expected: "a finite number >= 0",
            });
        }
    }
    if params.max_gap == 0.0 && params.pairs.is_empty() && params.n_welds > 0 {
        return Err(WeldError::BadParameter {
            name: "max_gap",
            value: 0.0,
            expected: "> 0 when pairs are searched for",
        });
    }
    Ok(())
}

/// Candidate pairs: vertices closer than the gap whose surfaces face each other (each lies in
/// front of the other, within about 70 degrees of its normal), closest first. Then, greedily,
/// the first candidates far enough from earlier welds whose geodesic distance exceeds the
/// minimum.
fn find_pairs(
    mesh: &Mesh,
    solver: &dyn DistanceSolver,
    params: &WeldParams,
    size: f64,
) -> (Vec<(usize, usize)>, usize) {
    if params.n_welds == 0 {
        return (Vec::new(), 0);
    }
    let max_gap = params.max_gap * size;
    let min_geodesic = params.min_geodesic * size;
    let min_separation = params.min_separation * size;
    let normals = mesh.vertex_normals();
    let positions = mesh.positions();
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(positions);
    const FACING: f64 = 0.35;

    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    for (a, &pa) in positions.iter().enumerate() {
        for found in tree.within_unsorted::<SquaredEuclidean>(&pa, max_gap * max_gap) {
            let b = found.item as usize;
            if b <= a {
                continue;
            }
            let d = vec3::sub(positions[b], pa);
            let gap = vec3::norm(d);
            if gap == 0.0 {
                continue;
            }
            if vec3::dot(d, normals[a]) > FACING * gap && -vec3::dot(d, normals[b]) > FACING * gap {
                candidates.push((gap, a, b));
            }
        }
    }
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));

    let near =
        |p: usize, q: usize, radius: f64| vec3::distance(positions[p], positions[q]) < radius;
    let mut chosen: Vec<(usize, usize)> = Vec::new();
    let mut rejected: Vec<(usize, usize)> = Vec::new();
    let mut checked = 0;
    for &(_, a, b) in &candidates {
        if chosen.len() == params.n_welds || checked == MAX_CANDIDATE_CHECKS {
            break;
        }
        let too_close_to_weld = chosen.iter().any(|&(p, q)| {
            [p, q]
                .iter()
                .any(|&w| near(a, w, min_separation) || near(b, w, min_separation))
        });
        // A candidate beside a rejected one (both ends within the gap) is rejected too.
        let beside_rejected = rejected.iter().any(|&(p, q)| {
            (near(a, p, max_gap) && near(b, q, max_gap))
                || (near(a, q, max_gap) && near(b, p, max_gap))
        });
        if too_close_to_weld || beside_rejected {
            continue;
        }
        checked += 1;
        let reached = solver.distances(
            &[a],
            &Stop {
                max_distance: min_geodesic,
                targets: &[b],
            },
        )[b];
        if reached.is_finite() {
            rejected.push((a, b));
        } else {
            chosen.push((a, b));
        }
    }
    (chosen, checked)
}

/// The two triangles of a bridge from vertex `a` to vertex `b`: the quad `a, a2, b2, b`, where
/// `a2` and `b2` are neighbours of `a` and `b` chosen so that the edges `a-a2` and `b-b2` are
/// as parallel as possible and across the gap (a flat, untwisted strip).
fn bridge(mesh: &Mesh, adjacency: &mesh::Adjacency, a: usize, b: usize) -> Option<[[u32; 3]; 2]> {
    let (pa, pb) = (mesh.position(a), mesh.position(b));
    let across = vec3::normalized(vec3::sub(pb, pa));
    let side = |v: usize, w: u32| {
        let e = vec3::sub(mesh.position(w as usize), mesh.position(v));
        // The part of the edge perpendicular to the gap.
        vec3::sub(e, vec3::scale(across, vec3::dot(e, across)))
    };
    let mut best: Option<(f64, u32, u32)> = None;
    for &a2 in adjacency.of(a) {
        for &b2 in adjacency.of(b) {
            if a2 as usize == b || b2 as usize == a || a2 == b2 {
                continue;
            }
            let score = vec3::dot(side(a, a2), side(b, b2));
            if best.is_none_or(|(s, _, _)| score > s) {
                best = Some((score, a2, b2));
            }
        }
    }
    let (_, a2, b2) = best?;
    let (a, b) = (a as u32, b as u32);
    Some([[a, a2, b2], [a, b2, b]])
}
