//! Topology-preserving half-edge collapses that shrink a manifold mesh onto a set of kept
//! vertices, guided by their Voronoi cells: each other vertex is merged, farthest first, into
//! the neighbour of its own cell nearest to the cell's sample, so that where the Voronoi dual is
//! a valid triangulation the result is exactly that dual. A collapse is made only if it keeps
//! the surface a manifold of the same topology (the link condition of Dey et al. 1999, no pinch
//! between two boundary vertices, no duplicated triangle) and, while possible, flips no triangle.

use mesh::{Mesh, vec3};

/// The outcome of [`collapse_onto`].
pub(crate) struct Collapsed {
    /// Surviving triangles, in full-mesh vertex indices.
    pub(crate) triangles: Vec<[u32; 3]>,
    /// Vertices that are not kept but could not be removed without changing the topology.
    pub(crate) stuck: usize,
}

struct Work<'a> {
    mesh: &'a Mesh,
    triangles: Vec<[u32; 3]>,
    alive: Vec<bool>,
    /// Triangles around each vertex (dead ones are skipped and dropped lazily).
    around: Vec<Vec<u32>>,
}

impl Work<'_> {
    fn live_around(&self, v: usize) -> impl Iterator<Item = u32> + '_ {
        self.around[v]
            .iter()
            .copied()
            .filter(|&t| self.alive[t as usize])
    }

    /// The neighbours of `v` with the number of triangles on each edge, sorted by neighbour.
    fn neighbours(&self, v: usize) -> Vec<(u32, u32)> {
        let mut all: Vec<u32> = self
            .live_around(v)
            .flat_map(|t| self.triangles[t as usize])
            .filter(|&x| x as usize != v)
            .collect();
        all.sort_unstable();
        let mut counted: Vec<(u32, u32)> = Vec::with_capacity(all.len() / 2 + 1);
        for x in all {
            match counted.last_mut() {
                Some((y, c)) if *y == x => *c += 1,
                _ => counted.push((x, 1)),
            }
        }
        counted
    }

    fn is_boundary(&self, v: usize) -> bool {
        self.neighbours(v).iter().any(|&(_, c)| c == 1)
    }

    /// Whether merging `v` into its neighbour `u` keeps the mesh a manifold of the same
    /// topology (and, with `keep_orientation`, turns no triangle by more than 90°).
    fn can_collapse(&self, v: usize, u: usize, keep_orientation: bool) -> bool {
        let shared: Vec<u32> = self
            .live_around(v)
            .filter(|&t| self.triangles[t as usize].contains(&(u as u32)))
            .collect();
        if shared.is_empty() {
            return false;
        }
        let mut opposite: Vec<u32> = shared
            .iter()
            .map(|&t| {
                *self.triangles[t as usize]
                    .iter()
                    .find(|&&x| x as usize != u && x as usize != v)
                    .expect("a triangle has three vertices")
            })
            .collect();
        opposite.sort_unstable();
        let nv = self.neighbours(v);
        let nu = self.neighbours(u);
        let common: Vec<u32> = nv
            .iter()
            .filter(|(x, _)| nu.binary_search_by_key(x, |&(y, _)| y).is_ok())
            .map(|&(x, _)| x)
            .collect();
        if common != opposite {
            return false;
        }
        let interior_edge = shared.len() == 2;
        if interior_edge && nv.iter().any(|&(_, c)| c == 1) && self.is_boundary(u) {
            return false; // would pinch the surface at u
        }
        // No triangle may appear twice, and none may turn over.
        let u_triangles: Vec<[u32; 3]> = self
            .live_around(u)
            .map(|t| sorted(self.triangles[t as usize]))
            .collect();
        for t in self.live_around(v) {
            if shared.contains(&t) {
                continue;
            }
            let before = self.triangles[t as usize];
            let after = before.map(|x| if x as usize == v { u as u32 } else { x });
            if u_triangles.contains(&sorted(after)) {
                return false;
            }
            if keep_orientation {
                let n0 = self.normal(before);
                let n1 = self.normal(after);
                if vec3::dot(n0, n1) <= 0.0 {
                    return false;
                }
            }
        }
        true
    }

    fn normal(&self, t: [u32; 3]) -> [f64; 3] {
        let p = t.map(|x| self.mesh.position(x as usize));
        vec3::triangle_area_vector(p[0], p[1], p[2])
    }

    fn collapse(&mut self, v: usize, u: usize) {
        let around_v = std::mem::take(&mut self.around[v]);
        for t in around_v {
            if !self.alive[t as usize] {
                continue;
            }
            let tri = &mut self.triangles[t as usize];
            if tri.contains(&(u as u32)) {
                self.alive[t as usize] = false;
            } else {
                for x in tri.iter_mut() {
                    if *x as usize == v {
                        *x = u as u32;
                    }
                }
                self.around[u].push(t);
            }
        }
        let alive = &self.alive;
        self.around[u].retain(|&t| alive[t as usize]);
    }
}

fn sorted(mut t: [u32; 3]) -> [u32; 3] {
    t.sort_unstable();
    t
}

/// Collapses every vertex of `mesh` (a manifold, possibly with boundary) that is not `kept`
/// into the kept ones. `cell[v]` is the Voronoi cell of each vertex and `distance[v]` its
/// distance to the cell's sample.
pub(crate) fn collapse_onto(
    mesh: &Mesh,
    kept: &[bool],
    cell: &[u32],
    distance: &[f64],
) -> Collapsed {
    let n = mesh.n_vertices();
    let mut around = vec![Vec::new(); n];
    for (t, tri) in mesh.triangles().iter().enumerate() {
        for &x in tri {
            around[x as usize].push(t as u32);
        }
    }
    let mut work = Work {
        mesh,
        triangles: mesh.triangles().to_vec(),
        alive: vec![true; mesh.n_triangles()],
        around,
    };
    let mut pending: Vec<usize> = (0..n).filter(|&v| !kept[v]).collect();
    pending.sort_by(|&a, &b| distance[b].total_cmp(&distance[a]).then(a.cmp(&b)));
    // Stage 0: only into the own cell, nearer to its sample, keeping orientation; stage 1: into
    // any neighbour, keeping orientation; stage 2: into any neighbour. Each stage repeats until
    // it makes no progress.
    for stage in 0..3 {
        loop {
            let before = pending.len();
            pending.retain(|&v| {
                let mut targets: Vec<(bool, f64, usize)> = work
                    .neighbours(v)
                    .iter()
                    .map(|&(u, _)| u as usize)
                    .filter(|&u| stage > 0 || (cell[u] == cell[v] && distance[u] <= distance[v]))
                    .map(|u| (cell[u] != cell[v], distance[u], u))
                    .collect();
                targets.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
                match targets
                    .iter()
                    .find(|&&(_, _, u)| work.can_collapse(v, u, stage < 2))
                {
                    Some(&(_, _, u)) => {
                        work.collapse(v, u);
                        false
                    }
                    None => true,
                }
            });
            if pending.len() == before {
                break;
            }
        }
    }
    Collapsed {
        triangles: work
            .triangles
            .iter()
            .zip(&work.alive)
            .filter(|(_, a)| **a)
            .map(|(t, _)| *t)
            .collect(),
        stuck: pending.len(),
    }
}
