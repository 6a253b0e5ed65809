//! Sample meshes: the paper's r-covering of a surface by farthest-point samples, with the
//! connectivity the joint distance needs.
//!
//! The triangles are the dual of the discrete geodesic Voronoi diagram of the samples: each
//! full-mesh vertex belongs to the cell of a sample (connected cells grown in order of the
//! distance to the samples), two samples are joined by an edge when their cells meet along a
//! full-mesh edge, and a full-mesh triangle whose three corners lie in three different cells
//! gives the sample triangle of those cells, oriented as it is. On a fine enough sampling of a
//! manifold this is a triangulation of the same topology (Leibon and Letscher 2000); on a
//! coarse one, or where four cells meet at a point, it need not be. So the dual is realised by
//! topology-preserving edge collapses of the full mesh onto the samples
//! ([`Connectivity::Collapsed`]), which equal the dual where it is a triangulation and keep the
//! input's topology where it is not. A non-manifold input (a welded shape) is triangulated on
//! its manifold core, without the triangles that give an edge a third one (the bridges); the
//! cells those join are still edges of the sample graph, so the welds shorten its paths.
//! [`SampleTopology`] reports what the triangles are, so no caller gets a broken mesh
//! unknowingly.

use std::collections::{BTreeMap, BTreeSet};

use mesh::{EdgeCounts, Mesh, MeshError, vec3};

use crate::collapse::collapse_onto;
use crate::farthest_point::{FirstSample, NO_SAMPLE, farthest_point_sampling};
use crate::solver::DistanceSolver;

/// N farthest-point samples of a mesh with the triangles and edges of their Voronoi dual.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleMesh {
    /// The full-mesh vertex of each sample, in the order farthest point sampling chose them.
    pub samples: Vec<usize>,
    /// Sample positions (those of their full-mesh vertices).
    pub positions: Vec<[f64; 3]>,
    /// Dual triangles, as indices into `samples`, oriented as the full mesh; no triangle twice.
    pub triangles: Vec<[u32; 3]>,
    /// Pairs of samples whose Voronoi cells meet, and the edges of the triangles (`a < b`,
    /// sorted): the sample graph. It is connected on every component of the full mesh that holds
    /// a sample, and welded bridges give edges across the weld.
    pub edges: Vec<[u32; 2]>,
    /// Each full-mesh vertex's sample (its Voronoi cell), as an index into `samples`;
    /// [`NO_SAMPLE`] on components that hold none.
    pub nearest_sample: Vec<u32>,
    /// Each full-mesh vertex's distance to its sample (mesh units).
    pub distance_to_samples: Vec<f64>,
    /// The covering radius: the largest distance from a reached vertex to its sample.
    pub covering_radius: f64,
    /// Where the triangles fail to be a 2-manifold, and their Euler characteristic.
    pub topology: SampleTopology,
}

/// How a sample mesh's triangles were made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Connectivity {
    /// Topology-preserving collapses of the full mesh (of its manifold core, for non-manifold
    /// inputs) onto the samples, each vertex into its own Voronoi cell where possible: the
    /// Voronoi dual wherever that is a triangulation, and a manifold of the input's topology
    /// everywhere.
    Collapsed,
    /// The plain Voronoi dual: used where collapses would have had to change the topology
    /// (`stuck_vertices`).
    VoronoiDual,
}

/// Topological checks of a sample mesh's triangles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleTopology {
    /// How the triangles were made.
    pub connectivity: Connectivity,
    /// Full-mesh vertices that no topology-preserving collapse could remove (then the
    /// triangles are the plain dual).
    pub stuck_vertices: usize,
    /// Holes of the input closed by the collapses because they were too small to keep.
    pub capped_holes: usize,
    /// Input triangles outside its manifold core (a welded mesh's bridges): the cells they
    /// join are edges of the sample graph, but not of its triangles.
    pub left_out_triangles: usize,
    /// V - E + F of the triangles (V: samples, E: edges of the triangles).
    pub euler_characteristic: i64,
    /// Triangle edges with one triangle.
    pub boundary_edges: usize,
    /// Triangle edges with three or more triangles.
    pub non_manifold_edges: usize,
    /// Edges whose two triangles run along them the same way (inconsistent orientation, which
    /// the sample mesh inherits from an inconsistently oriented input).
    pub misoriented_edges: usize,
    /// Samples whose triangles form more than one fan.
    pub non_manifold_vertices: usize,
    /// Samples in no triangle.
    pub isolated_samples: usize,
    /// Components of the sample graph (`edges`).
    pub graph_components: usize,
}

impl SampleTopology {
    /// Every edge in two consistently oriented triangles and every sample a single fan: a
    /// closed, oriented 2-manifold.
    pub fn is_closed_manifold(&self) -> bool {
        self.is_manifold() && self.boundary_edges == 0
    }

    /// A 2-manifold, possibly with boundary.
    pub fn is_manifold(&self) -> bool {
        self.non_manifold_edges == 0
            && self.non_manifold_vertices == 0
            && self.isolated_samples == 0
    }
}

impl SampleMesh {
    /// `n_samples` farthest-point samples of `full` (distances from `solver`, which must be a
    /// solver on `full`) and their Voronoi dual.
    ///
    /// # Panics
    /// If `n_samples` is zero, `solver` is on another mesh, or the first vertex is out of range.
    pub fn new(
        full: &Mesh,
        solver: &dyn DistanceSolver,
        n_samples: usize,
        first: FirstSample,
    ) -> Self {
        assert_eq!(
            solver.n_vertices(),
            full.n_vertices(),
            "the solver is on another mesh"
        );
        let fps = farthest_point_sampling(solver, n_samples, first);
        // Non-manifold inputs (welded ones) are triangulated on their manifold core, the input
        // without the triangles that would give an edge a third one (the welding bridges); the
        // left-out triangles still join cells in the sample graph below.
        let (core, left_out_triangles) = manifold_core(full);
        let base = core.as_ref().unwrap_or(full);
        let cell = &connected_cells(base, full, &fps.indices, &fps.distance_to_samples);
        let mut edges = BTreeSet::new();
        for &[a, b] in full.edges().iter() {
            let (ca, cb) = (cell[a as usize], cell[b as usize]);
            if ca != cb && ca != NO_SAMPLE && cb != NO_SAMPLE {
                edges.insert([ca.min(cb), ca.max(cb)]);
            }
        }
        // Collapse the (core) manifold onto the samples; where that cannot keep the topology,
        // the plain dual.
        let stuck_vertices;
        let mut capped_holes = 0;
        let mut collapsed = None;
        {
            let mut kept = vec![false; full.n_vertices()];
            for &s in &fps.indices {
                kept[s] = true;
            }
            let mut result = collapse_onto(base, &kept, cell, &fps.distance_to_samples);
            if result.stuck > 0 {
                // Holes smaller than the sample spacing cannot keep three boundary vertices
                // each: cap them (a fan to a vertex at the hole's centroid, which is collapsed
                // like any other) and try again.
                if let Some((capped, holes)) = cap_holes(base) {
                    let mut kept = kept.clone();
                    let mut cells = cell.clone();
                    let mut distance = fps.distance_to_samples.clone();
                    for hole in &holes {
                        kept.push(false);
                        // The hole's vertex joins the cell of the hole's first vertex, last.
                        cells.push(cell[hole[0] as usize]);
                        distance.push(f64::INFINITY);
                    }
                    let retry = collapse_onto(&capped, &kept, &cells, &distance);
                    if retry.stuck < result.stuck {
                        capped_holes = holes.len();
                        result = retry;
                    }
                }
            }
            stuck_vertices = result.stuck;
            if result.stuck == 0 {
                collapsed = Some(result.triangles);
            }
        }
        let (connectivity, source_triangles) = match &collapsed {
            Some(t) => (Connectivity::Collapsed, t.as_slice()),
            None => (Connectivity::VoronoiDual, full.triangles()),
        };
        let mut triangles = BTreeSet::new();
        for &[a, b, c] in source_triangles {
            let t = [cell[a as usize], cell[b as usize], cell[c as usize]];
            if t[0] != t[1] && t[1] != t[2] && t[2] != t[0] && !t.contains(&NO_SAMPLE) {
                triangles.insert(rotate_smallest_first(t));
            }
        }
        let triangles: Vec<[u32; 3]> = triangles.into_iter().collect();
        // Collapses that had to cross a cell border join samples whose cells do not touch.
        for t in &triangles {
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                edges.insert([a.min(b), a.max(b)]);
            }
        }
        let edges: Vec<[u32; 2]> = edges.into_iter().collect();
        let mut topology = check_topology(fps.indices.len(), &triangles, &edges);
        topology.connectivity = connectivity;
        topology.stuck_vertices = stuck_vertices;
        topology.capped_holes = capped_holes;
        topology.left_out_triangles = left_out_triangles;
        Self {
            positions: fps.indices.iter().map(|&v| full.position(v)).collect(),
            samples: fps.indices.clone(),
            triangles,
            edges,
            covering_radius: fps.covering_radius(),
            nearest_sample: cell.clone(),
            distance_to_samples: fps.distance_to_samples,
            topology,
        }
    }

    /// Number of samples.
    pub fn n_samples(&self) -> usize {
        self.samples.len()
    }

    /// The sample triangles as a [`Mesh`] on the sample positions (for writing out or for
    /// geometry); an error if there are no triangles or two samples share a position.
    pub fn to_mesh(&self) -> Result<Mesh, MeshError> {
        Mesh::new(self.positions.clone(), self.triangles.clone())
    }
}

/// Voronoi cells that are connected along mesh edges: vertices in increasing order of their
/// distance to the samples, each joining the cell of the already assigned neighbour `w` that
/// minimises `d(w) + |uw|` (the cell its distance came from). Assigning each vertex by its own
/// nearest sample instead lets the small errors of approximate distances near cell borders
/// make islands and ragged borders, which the dual turns into spurious triangles.
fn connected_cells(base: &Mesh, full: &Mesh, samples: &[usize], distance: &[f64]) -> Vec<u32> {
    let n = base.n_vertices();
    let mut cell = vec![NO_SAMPLE; n];
    for (k, &s) in samples.iter().enumerate() {
        cell[s] = k as u32;
    }
    let mut order: Vec<usize> = (0..n).filter(|&v| distance[v].is_finite()).collect();
    order.sort_by(|&a, &b| distance[a].total_cmp(&distance[b]).then(a.cmp(&b)));
    // Passes along `base`'s edges: a vertex whose assigned neighbours all come later (a local
    // minimum of approximate distances) is assigned on the next pass. Vertices that `base`
    // does not join to any cell (in no triangle of a non-manifold input's core) are then
    // assigned along the full mesh's edges.
    for graph in [base, full] {
        let adjacency = graph.vertex_adjacency();
        loop {
            let (mut waiting, mut assigned) = (false, false);
            for &u in &order {
                if cell[u] != NO_SAMPLE {
                    continue;
                }
                let best = adjacency
                    .of(u)
                    .iter()
                    .map(|&w| w as usize)
                    .filter(|&w| cell[w] != NO_SAMPLE)
                    .map(|w| {
                        let through =
                            distance[w] + vec3::distance(graph.position(u), graph.position(w));
                        (through, w)
                    })
                    .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                match best {
                    Some((_, w)) => {
                        cell[u] = cell[w];
                        assigned = true;
                    }
                    None => waiting = true,
                }
            }
            if !waiting {
                return cell;
            }
            if !assigned {
                break;
            }
        }
    }
    cell
}

/// The input's manifold core, if it is not a manifold itself: its triangles in order, leaving
/// out each that would give one of its edges a third triangle; and how many were left out.
fn manifold_core(mesh: &Mesh) -> (Option<Mesh>, usize) {
    if mesh.edge_counts().n_nonmanifold == 0 {
        return (None, 0);
    }
    let mut uses: BTreeMap<[u32; 2], u8> = BTreeMap::new();
    let mut kept = Vec::with_capacity(mesh.n_triangles());
    for t in mesh.triangles() {
        let edges = [0, 1, 2].map(|i| {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            [a.min(b), a.max(b)]
        });
        if edges.iter().all(|e| uses.get(e).copied().unwrap_or(0) < 2) {
            for e in edges {
                *uses.entry(e).or_default() += 1;
            }
            kept.push(*t);
        }
    }
    let left_out = mesh.n_triangles() - kept.len();
    (Mesh::new(mesh.positions().to_vec(), kept).ok(), left_out)
}

/// `mesh` with each boundary loop closed by a fan to a new vertex at the loop's centroid, and
/// the loops (in `mesh` vertices); `None` if it has no boundary or a loop cannot be traced.
fn cap_holes(mesh: &Mesh) -> Option<(Mesh, Vec<Vec<u32>>)> {
    // Boundary edges in the direction their one triangle runs along them.
    let mut uses: BTreeMap<[u32; 2], ([u32; 2], usize)> = BTreeMap::new();
    for t in mesh.triangles() {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            let entry = uses.entry([a.min(b), a.max(b)]).or_insert(([a, b], 0));
            entry.1 += 1;
        }
    }
    let boundary: Vec<[u32; 2]> = uses.values().filter(|e| e.1 == 1).map(|e| e.0).collect();
    if boundary.is_empty() {
        return None;
    }
    // Trace loops through the undirected boundary graph (robust to inconsistent orientation).
    let mut at: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (k, &[a, b]) in boundary.iter().enumerate() {
        at.entry(a).or_default().push(k);
        at.entry(b).or_default().push(k);
    }
    if at.values().any(|edges| edges.len() != 2) {
        return None; // a vertex where boundaries touch
    }
    let mut used = vec![false; boundary.len()];
    let mut positions = mesh.positions().to_vec();
    let mut triangles = mesh.triangles().to_vec();
    let mut loops = Vec::new();
    for start in 0..boundary.len() {
        if used[start] {
            continue;
        }
        let mut members = Vec::new();
        let mut edge = start;
        let mut vertex = boundary[start][1];
        while !used[edge] {
            used[edge] = true;
            members.push(edge);
            let next = at[&vertex].iter().copied().find(|&e| e != edge)?;
            let [a, b] = boundary[next];
            vertex = if a == vertex { b } else { a };
            edge = next;
        }
        let centre = positions.len() as u32;
        let mut sum = [0.0; 3];
        let mut loop_vertices = Vec::with_capacity(members.len());
        for &e in &members {
            let [a, b] = boundary[e];
            triangles.push([b, a, centre]);
            sum = vec3::add(sum, mesh.position(a as usize));
            loop_vertices.push(a);
        }
        positions.push(vec3::scale(sum, 1.0 / members.len() as f64));
        loops.push(loop_vertices);
    }
    Some((Mesh::new(positions, triangles).ok()?, loops))
}

/// The same oriented triangle with its smallest index first, so duplicates compare equal.
fn rotate_smallest_first(t: [u32; 3]) -> [u32; 3] {
    let k = (0..3).min_by_key(|&i| t[i]).expect("three corners");
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

fn check_topology(n: usize, triangles: &[[u32; 3]], graph_edges: &[[u32; 2]]) -> SampleTopology {
    let mut in_triangle = vec![false; n];
    for &v in triangles.iter().flatten() {
        in_triangle[v as usize] = true;
    }
    let edges = EdgeCounts::of(triangles);
    SampleTopology {
        connectivity: Connectivity::VoronoiDual,
        stuck_vertices: 0,
        capped_holes: 0,
        left_out_triangles: 0,
        euler_characteristic: n as i64 - edges.n_edges as i64 + triangles.len() as i64,
        boundary_edges: edges.n_boundary,
        non_manifold_edges: edges.n_nonmanifold,
        misoriented_edges: edges.n_misoriented,
        non_manifold_vertices: count_non_manifold_vertices(n, triangles),
        isolated_samples: in_triangle.iter().filter(|&&t| !t).count(),
        graph_components: count_components(n, graph_edges),
    }
}

/// Vertices whose incident triangles do not form one fan: the triangles around a vertex, joined
/// when they share an edge at it, make more than one group.
fn count_non_manifold_vertices(n: usize, triangles: &[[u32; 3]]) -> usize {
    let mut around: Vec<Vec<[u32; 2]>> = vec![Vec::new(); n];
    for t in triangles {
        for i in 0..3 {
            around[t[i] as usize].push([t[(i + 1) % 3], t[(i + 2) % 3]]);
        }
    }
    around
        .iter()
        .filter(|link| {
            if link.is_empty() {
                return false;
            }
            // The link of the vertex: opposite edges joined at shared neighbours.
            let mut names: Vec<u32> = link.iter().flatten().copied().collect();
            names.sort_unstable();
            names.dedup();
            let local: Vec<[u32; 2]> = link
                .iter()
                .map(|e| e.map(|x| names.binary_search(&x).expect("named") as u32))
                .collect();
            count_components(names.len(), &local) > 1
        })
        .count()
}

/// Connected components of a graph on `n` vertices (isolated vertices count).
fn count_components(n: usize, edges: &[[u32; 2]]) -> usize {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn root(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    let mut components = n;
    for &[a, b] in edges {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        if ra != rb {
            parent[ra as usize] = rb;
            components -= 1;
        }
    }
    components
}
