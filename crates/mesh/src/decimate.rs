//! Decimation by quadric error metrics (Garland and Heckbert, SIGGRAPH 1997): edges are
//! collapsed in order of the squared distance their merged vertex would have to the planes of
//! both ends' original triangles, until the mesh has the vertices asked for.
//!
//! It makes other meshings of a shape: the triangles follow the shape's curvature rather than
//! the input's layout, and two poses of one triangulation come out with different ones, since
//! the order of collapses follows each pose's geometry. Each collapse keeps the surface a
//! manifold where it was one (the link condition), turns no triangle over and makes none much
//! thinner than the thinner of 0.1 and what it was (in the quality `4√3 area / Σ edge²`, 1 for
//! an equilateral triangle); vertices on a boundary or a non-manifold edge stay where they are.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::error::{Location, MeshError};
use crate::mesh::Mesh;
use crate::vec3::{self, Vec3};

/// A triangle thinner than this (and thinner than it was) is not made by a collapse.
const MIN_QUALITY: f64 = 0.1;

/// `mesh` with `target_vertices` vertices, by edge collapses of least quadric error. Vertices
/// keep their order among themselves; triangles keep theirs.
pub fn decimate(mesh: &Mesh, target_vertices: usize) -> Result<Mesh, MeshError> {
    let n = mesh.n_vertices();
    let refuse = |reason: String| MeshError::Decimation {
        vertices: n,
        target: target_vertices,
        reason,
    };
    if target_vertices < 4 || target_vertices > n {
        return Err(refuse(format!(
            "the target must be at least 4 and at most the mesh's {n} vertices (decimation only removes vertices)"
        )));
    }
    let mut state = State::new(mesh);
    let mut heap = BinaryHeap::new();
    for [a, b] in mesh.edges() {
        state.push(&mut heap, a, b);
    }
    let mut alive = n;
    while alive > target_vertices {
        let Some(Reverse((_, a, b, stamp_a, stamp_b))) = heap.pop() else {
            return Err(refuse(format!(
                "it stopped at {alive} vertices: no edge left can be collapsed without breaking the surface (a fold, a sliver or a non-manifold edge)"
            )));
        };
        if state.stamp[a as usize] != stamp_a || state.stamp[b as usize] != stamp_b {
            continue;
        }
        let target = state.placement(a, b).1;
        if state.collapse(a, b, target) {
            alive -= 1;
            for w in state.neighbours(a) {
                state.push(&mut heap, a, w);
            }
        }
    }
    state.into_mesh()
}

/// A collapse waiting in the heap: its error (as ordered bits of a non-negative number), its
/// edge and both ends' stamps when it was costed.
type Candidate = Reverse<(u64, u32, u32, u32, u32)>;

struct State {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    triangle_alive: Vec<bool>,
    /// Each vertex's live triangles.
    around: Vec<Vec<u32>>,
    quadrics: Vec<[f64; 10]>,
    /// Vertices that stay: removed, on a boundary or on a non-manifold edge.
    locked: Vec<bool>,
    /// Bumped whenever a vertex moves or dies, so that its old candidates are stale.
    stamp: Vec<u32>,
}

impl State {
    fn new(mesh: &Mesh) -> Self {
        let n = mesh.n_vertices();
        let positions = mesh.positions().to_vec();
        let triangles = mesh.triangles().to_vec();
        let mut around = vec![Vec::new(); n];
        let mut quadrics = vec![[0.0; 10]; n];
        for (t, tri) in triangles.iter().enumerate() {
            let [a, b, c] = tri.map(|v| positions[v as usize]);
            let cross = vec3::cross(vec3::sub(b, a), vec3::sub(c, a));
            let length = vec3::norm(cross);
            for &v in tri {
                around[v as usize].push(t as u32);
            }
            if length == 0.0 {
                continue;
            }
            // The plane's quadric, weighted by the triangle's area.
            let normal = vec3::scale(cross, 1.0 / length);
            let plane = [normal[0], normal[1], normal[2], -vec3::dot(normal, a)];
            let q = plane_quadric(plane, 0.5 * length);
            for &v in tri {
                add_quadric(&mut quadrics[v as usize], &q);
            }
        }
        let mut locked = vec![false; n];
        let mut count = std::collections::HashMap::new();
        for tri in &triangles {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_insert(0u32) += 1;
            }
        }
        for (&(a, b), &c) in &count {
            if c != 2 {
                locked[a as usize] = true;
                locked[b as usize] = true;
            }
        }
        Self {
            positions,
            triangle_alive: vec![true; triangles.len()],
            triangles,
            around,
            quadrics,
            locked,
            stamp: vec![0; n],
        }
    }

    /// The error of collapsing edge `ab` and where its vertex goes: the least-error point of
    /// the summed quadric where it is well defined and near the edge, else the better of the
    /// two ends and the midpoint.
    fn placement(&self, a: u32, b: u32) -> (f64, Vec3) {
        let mut q = self.quadrics[a as usize];
        add_quadric(&mut q, &self.quadrics[b as usize]);
        let (pa, pb) = (self.positions[a as usize], self.positions[b as usize]);
        let middle = vec3::scale(vec3::add(pa, pb), 0.5);
        let mut candidates = vec![pa, pb, middle];
        if let Some(x) = quadric_minimum(&q)
            && vec3::distance(x, middle) <= vec3::distance(pa, pb)
        {
            candidates.push(x);
        }
        candidates
            .into_iter()
            .map(|x| (quadric_error(&q, x).max(0.0), x))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .expect("three candidates")
    }

    fn push(&self, heap: &mut BinaryHeap<Candidate>, a: u32, b: u32) {
        if self.locked[a as usize] || self.locked[b as usize] {
            return;
        }
        let (error, _) = self.placement(a, b);
        heap.push(Reverse((
            error.to_bits(),
            a.min(b),
            a.max(b),
            self.stamp[a.min(b) as usize],
            self.stamp[a.max(b) as usize],
        )));
    }

    fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut out: Vec<u32> = self.around[v as usize]
            .iter()
            .flat_map(|&t| self.triangles[t as usize])
            .filter(|&w| w != v)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Collapses `b` into `a` at `target` if that keeps the surface sound; whether it did.
    fn collapse(&mut self, a: u32, b: u32, target: Vec3) -> bool {
        let shared: Vec<u32> = self.around[a as usize]
            .iter()
            .copied()
            .filter(|&t| self.triangles[t as usize].contains(&b))
            .collect();
        // The link condition: the ends' common neighbours are the two triangles' third corners.
        let (na, nb) = (self.neighbours(a), self.neighbours(b));
        let common = na.iter().filter(|w| nb.binary_search(w).is_ok()).count();
        if shared.len() != 2 || common != 2 {
            return false;
        }
        // Every triangle that stays keeps its side up and does not become a sliver.
        for &v in &[a, b] {
            for &t in &self.around[v as usize] {
                if shared.contains(&t) {
                    continue;
                }
                let before = self.triangles[t as usize].map(|w| self.positions[w as usize]);
                let after = self.triangles[t as usize].map(|w| {
                    if w == a || w == b {
                        target
                    } else {
                        self.positions[w as usize]
                    }
                });
                let (n0, n1) = (normal(before), normal(after));
                if vec3::dot(n0, n1) <= 0.0 || vec3::norm(n1) == 0.0 {
                    return false;
                }
                if quality(after) < MIN_QUALITY.min(quality(before)) {
                    return false;
                }
            }
        }
        for &t in &shared {
            self.triangle_alive[t as usize] = false;
            for w in self.triangles[t as usize] {
                self.around[w as usize].retain(|&s| s != t);
            }
        }
        let moved = std::mem::take(&mut self.around[b as usize]);
        for &t in &moved {
            for w in self.triangles[t as usize].iter_mut() {
                if *w == b {
                    *w = a;
                }
            }
        }
        self.around[a as usize].extend(moved);
        let qb = self.quadrics[b as usize];
        add_quadric(&mut self.quadrics[a as usize], &qb);
        self.positions[a as usize] = target;
        self.locked[b as usize] = true;
        self.stamp[a as usize] += 1;
        self.stamp[b as usize] += 1;
        true
    }

    fn into_mesh(self) -> Result<Mesh, MeshError> {
        let mut used = vec![false; self.positions.len()];
        let live: Vec<[u32; 3]> = self
            .triangles
            .iter()
            .zip(&self.triangle_alive)
            .filter(|(_, alive)| **alive)
            .map(|(t, _)| *t)
            .collect();
        for &v in live.iter().flatten() {
            used[v as usize] = true;
        }
        let mut index = vec![u32::MAX; self.positions.len()];
        let mut positions = Vec::new();
        for (v, p) in self.positions.iter().enumerate() {
            if used[v] {
                index[v] = positions.len() as u32;
                positions.push(*p);
            }
        }
        let triangles = live.iter().map(|t| t.map(|v| index[v as usize])).collect();
        Mesh::new(positions, triangles).map_err(|e| MeshError::Empty {
            at: Location::default(),
            what: format!("after decimation: {e}"),
        })
    }
}

fn normal([a, b, c]: [Vec3; 3]) -> Vec3 {
    vec3::cross(vec3::sub(b, a), vec3::sub(c, a))
}

/// `4√3 area / Σ edge²`: 1 for an equilateral triangle, 0 for a degenerate one.
fn quality(corners: [Vec3; 3]) -> f64 {
    let [a, b, c] = corners;
    let edges = vec3::dot(vec3::sub(b, a), vec3::sub(b, a))
        + vec3::dot(vec3::sub(c, b), vec3::sub(c, b))
        + vec3::dot(vec3::sub(a, c), vec3::sub(a, c));
    if edges == 0.0 {
        return 0.0;
    }
    2.0 * 3f64.sqrt() * vec3::norm(normal(corners)) / edges
}

/// `w · p pᵀ` of the plane `p = (a, b, c, d)`, upper triangle row by row.
fn plane_quadric(p: [f64; 4], w: f64) -> [f64; 10] {
    let mut q = [0.0; 10];
    let mut k = 0;
    for i in 0..4 {
        for j in i..4 {
            q[k] = w * p[i] * p[j];
            k += 1;
        }
    }
    q
}

fn add_quadric(q: &mut [f64; 10], other: &[f64; 10]) {
    q.iter_mut().zip(other).for_each(|(x, y)| *x += y);
}

/// `[x 1] Q [x 1]ᵀ`.
fn quadric_error(q: &[f64; 10], x: Vec3) -> f64 {
    let [a, b, c, d, e, f, g, h, i, j] = *q;
    let [x, y, z] = x;
    a * x * x
        + 2.0 * b * x * y
        + 2.0 * c * x * z
        + 2.0 * d * x
        + e * y * y
        + 2.0 * f * y * z
        + 2.0 * g * y
        + h * z * z
        + 2.0 * i * z
        + j
}

/// The point of least error, where the quadric's 3 × 3 part is well conditioned.
fn quadric_minimum(q: &[f64; 10]) -> Option<Vec3> {
    let [a, b, c, d, e, f, g, h, i, _] = *q;
    let m = [[a, b, c], [b, e, f], [c, f, h]];
    let rhs = [-d, -g, -i];
    let det = a * (e * h - f * f) - b * (b * h - f * c) + c * (b * f - e * c);
    let scale = a.abs().max(e.abs()).max(h.abs());
    // A NaN determinant fails this too.
    let well_conditioned = det.abs() > 1e-9 * scale * scale * scale;
    if !well_conditioned {
        return None;
    }
    // Cramer's rule.
    let solve = |col: usize| {
        let mut k = m;
        for r in 0..3 {
            k[r][col] = rhs[r];
        }
        let [[p, q, r], [s, t, u], [v, w, x]] = k;
        (p * (t * x - u * w) - q * (s * x - u * v) + r * (s * w - t * v)) / det
    };
    let x = [solve(0), solve(1), solve(2)];
    x.iter().all(|c| c.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::{grid, icosphere};

    /// Every edge in two triangles: a closed manifold.
    fn is_closed_manifold(mesh: &Mesh) -> bool {
        let mut count = std::collections::HashMap::new();
        for t in mesh.triangles() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        count.values().all(|&c| c == 2)
    }

    #[test]
    fn a_sphere_stays_a_sphere() {
        let sphere = icosphere(4, 1.0);
        let before = sphere.n_vertices();
        let small = decimate(&sphere, 400).unwrap();
        assert_eq!(small.n_vertices(), 400);
        assert!(before > 2000, "{before}");
        assert!(is_closed_manifold(&small));
        assert_eq!(small.euler_characteristic(), 2);
        // Every vertex near the sphere and every triangle facing out.
        for p in small.positions() {
            assert!((vec3::norm(*p) - 1.0).abs() < 0.01, "{p:?}");
        }
        for t in 0..small.n_triangles() {
            let corners = small.triangle_corners(t);
            let centre = vec3::scale(
                vec3::add(vec3::add(corners[0], corners[1]), corners[2]),
                1.0,
            );
            assert!(
                vec3::dot(normal(corners), centre) > 0.0,
                "triangle {t} turned over"
            );
        }
        let area = small.total_area();
        let exact = 4.0 * std::f64::consts::PI;
        assert!(area < exact && area > 0.97 * exact, "{area}");
    }

    /// A plane decimates at no error: it stays flat, its boundary stays, and so does its area.
    #[test]
    fn a_plane_keeps_its_boundary_and_area() {
        let plane = grid(12);
        let small = decimate(&plane, 60).unwrap();
        assert_eq!(small.n_vertices(), 60);
        assert!(small.positions().iter().all(|p| p[2] == 0.0));
        assert!(
            (small.total_area() - 121.0).abs() < 1e-9,
            "{}",
            small.total_area()
        );
        let on_boundary = |p: &Vec3| p[0] == 0.0 || p[0] == 11.0 || p[1] == 0.0 || p[1] == 11.0;
        assert_eq!(
            small.positions().iter().filter(|p| on_boundary(p)).count(),
            44
        );
        assert!(small.face_normals().iter().all(|n| n[2] > 0.0));
    }

    #[test]
    fn impossible_targets_are_refused() {
        let sphere = icosphere(1, 1.0);
        for target in [3, sphere.n_vertices() + 1] {
            let err = decimate(&sphere, target).unwrap_err().to_string();
            assert!(err.contains("at most the mesh's"), "{err}");
        }
        // A plane of 4 × 4 vertices has 4 inside, and only those may go: 3 of them at most.
        let err = decimate(&grid(4), 11).unwrap_err().to_string();
        assert!(err.contains("it stopped at 1"), "{err}");
        assert_eq!(decimate(&grid(4), 16).unwrap().n_vertices(), 16);
    }
}
