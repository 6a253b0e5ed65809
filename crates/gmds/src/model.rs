//! The model surface Ŷ: a triangulated set of samples with their geodesic distances, and points
//! on it given by a triangle and barycentric coordinates.
//!
//! Everything here is intrinsic: a triangle's edge lengths are the geodesic distances between
//! its corners (entries of the distance matrix), and a straight line inside a triangle is walked
//! across edges by unfolding the neighbouring triangle into its plane, as the GMDS papers do.

use ndarray::{Array2, ArrayView2};

use crate::error::GmdsError;

/// No triangle across this edge (a boundary, or an edge of more than two triangles).
const NO_NEIGHBOUR: u32 = u32::MAX;

/// Most triangles one straight step may cross: a bound on the walk, far above what a step of a
/// few triangle widths needs.
const MAX_HOPS: usize = 256;

/// A point on the model: a triangle and its barycentric coordinates (non-negative, summing to
/// one, in the order of the triangle's corners).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Triangle index into [`Model::triangles`].
    pub triangle: u32,
    /// Weights of the triangle's three corners.
    pub barycentric: [f64; 3],
}

/// The model surface: M samples, their triangles, and the M × M geodesic distances between
/// them (measured on the full-resolution surface).
#[derive(Debug, Clone)]
pub struct Model {
    positions: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    distances: Array2<f64>,
    /// The distance matrix's transpose where it is not exactly symmetric (within the 1e-9
    /// that [`Model::new`] accepts): its columns as contiguous rows.
    transposed: Option<Array2<f64>>,
    /// Per triangle, squared edge lengths `[ℓ01², ℓ12², ℓ20²]` (geodesic, from `distances`).
    edge_sq: Vec<[f64; 3]>,
    /// Per triangle, the triangle across the edge opposite each corner.
    neighbours: Vec<[u32; 3]>,
    /// Triangles around each sample (compressed rows).
    fan_start: Vec<usize>,
    fan: Vec<u32>,
    diameter: f64,
}

impl Model {
    /// A model from sample positions (used only to place embedded points in space), triangles
    /// over them, and their `n × n` geodesic distances (mesh units): symmetric, finite,
    /// non-negative.
    pub fn new(
        positions: Vec<[f64; 3]>,
        triangles: Vec<[u32; 3]>,
        distances: Array2<f64>,
    ) -> Result<Self, GmdsError> {
        let n = positions.len();
        if distances.dim() != (n, n) {
            return Err(GmdsError::DistanceShape {
                samples: n,
                rows: distances.nrows(),
                cols: distances.ncols(),
            });
        }
        check_square(distances.view())?;
        let distances = distances.as_standard_layout().into_owned();
        // The sampling's mean symmetrisation is exact (`(a + b) / 2` either way round), so
        // only other inputs pay for a second copy.
        let transposed =
            (distances != distances.t()).then(|| distances.t().as_standard_layout().into_owned());
        let triangles: Vec<[u32; 3]> = triangles
            .into_iter()
            .filter(|t| t.iter().all(|&v| (v as usize) < n))
            .collect();
        if triangles.is_empty() {
            return Err(GmdsError::NoTriangles);
        }
        let edge_sq = triangles
            .iter()
            .map(|t| {
                let l = |a: u32, b: u32| distances[[a as usize, b as usize]].powi(2);
                [l(t[0], t[1]), l(t[1], t[2]), l(t[2], t[0])]
            })
            .collect();
        let neighbours = neighbours(&triangles);
        let mut counts = vec![0usize; n + 1];
        for t in &triangles {
            for &v in t {
                counts[v as usize + 1] += 1;
            }
        }
        for v in 0..n {
            counts[v + 1] += counts[v];
        }
        let mut fill = counts.clone();
        let mut fan = vec![0u32; counts[n]];
        for (t_idx, t) in triangles.iter().enumerate() {
            for &v in t {
                fan[fill[v as usize]] = t_idx as u32;
                fill[v as usize] += 1;
            }
        }
        let diameter = distances.iter().copied().fold(0.0, f64::max);
        Ok(Self {
            positions,
            triangles,
            distances,
            transposed,
            edge_sq,
            neighbours,
            fan_start: counts,
            fan,
            diameter,
        })
    }

    /// The model of a sample mesh (its triangles) with the distances between its samples.
    pub fn from_sample_mesh(
        sample_mesh: &geodesic::SampleMesh,
        distances: Array2<f64>,
    ) -> Result<Self, GmdsError> {
        Self::new(
            sample_mesh.positions.clone(),
            sample_mesh.triangles.clone(),
            distances,
        )
    }

    /// Number of samples M.
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Sample positions (mesh units).
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    /// Triangles, as indices of samples.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The M × M geodesic distances between samples.
    pub fn distances(&self) -> ArrayView2<'_, f64> {
        self.distances.view()
    }

    /// The largest distance between two samples.
    pub fn diameter(&self) -> f64 {
        self.diameter
    }

    /// Whether sample `v` lies in at least one triangle (only those can hold embedded points).
    pub fn is_in_triangle(&self, v: usize) -> bool {
        self.fan_start[v + 1] > self.fan_start[v]
    }

    /// The triangles around sample `v`.
    pub fn fan(&self, v: usize) -> &[u32] {
        &self.fan[self.fan_start[v]..self.fan_start[v + 1]]
    }

    /// Sample `v` as a surface point, or, where `v` is in no triangle (an isolated sample of a
    /// coarse or welded sample mesh), the nearest sample that is.
    pub fn sample_point(&self, v: usize) -> SurfacePoint {
        if self.is_in_triangle(v) {
            return self.vertex_point(v);
        }
        let row = self.distances.row(v);
        let nearest = (0..self.n_vertices())
            .filter(|&w| self.is_in_triangle(w))
            .min_by(|&a, &b| row[a].total_cmp(&row[b]).then(a.cmp(&b)))
            .expect("a model has triangles");
        self.vertex_point(nearest)
    }

    /// Sample `v` as a surface point (in the first triangle of its fan).
    ///
    /// # Panics
    /// If `v` is in no triangle.
    pub fn vertex_point(&self, v: usize) -> SurfacePoint {
        let t = self.fan(v)[0];
        let mut barycentric = [0.0; 3];
        let corner = self.triangles[t as usize]
            .iter()
            .position(|&c| c as usize == v)
            .expect("the fan's triangles hold the vertex");
        barycentric[corner] = 1.0;
        SurfacePoint {
            triangle: t,
            barycentric,
        }
    }

    /// Where a surface point lies in space (the barycentric mean of its triangle's sample
    /// positions).
    pub fn position(&self, point: SurfacePoint) -> [f64; 3] {
        let t = self.triangles[point.triangle as usize];
        let mut out = [0.0; 3];
        for (k, &v) in t.iter().enumerate() {
            for (o, c) in out.iter_mut().zip(self.positions[v as usize]) {
                *o += point.barycentric[k] * c;
            }
        }
        out
    }

    /// Row `v` of the distance matrix.
    pub(crate) fn distance_row(&self, v: usize) -> &[f64] {
        self.distances.row(v).to_slice().expect("standard layout")
    }

    /// Column `v` of the distance matrix (the distances to sample `v`), contiguous.
    pub(crate) fn distance_column(&self, v: usize) -> &[f64] {
        match &self.transposed {
            Some(t) => t.row(v).to_slice().expect("standard layout"),
            None => self.distance_row(v),
        }
    }

    /// Sample `v` as a point of triangle `t` (one of its fan).
    pub(crate) fn corner_point(&self, t: u32, v: usize) -> SurfacePoint {
        let corner = self.triangles[t as usize]
            .iter()
            .position(|&c| c as usize == v)
            .expect("the triangle holds the vertex");
        let mut barycentric = [0.0; 3];
        barycentric[corner] = 1.0;
        SurfacePoint {
            triangle: t,
            barycentric,
        }
    }

    pub(crate) fn corners(&self, triangle: u32) -> [u32; 3] {
        self.triangles[triangle as usize]
    }

    pub(crate) fn edge_sq(&self, triangle: u32) -> [f64; 3] {
        self.edge_sq[triangle as usize]
    }

    /// The metric of a triangle in the coordinates `(β1, β2)` of a step `β1 (v1 - v0) +
    /// β2 (v2 - v0)`: its Gram matrix `[g11, g12, g22]`.
    pub(crate) fn gram(&self, triangle: u32) -> [f64; 3] {
        let [l01, l12, l20] = self.edge_sq[triangle as usize];
        [l01, 0.5 * (l01 + l20 - l12), l20]
    }

    /// Walks from `start` along the straight line of barycentric step `step` (summing to zero),
    /// crossing edges into neighbouring triangles unfolded into the plane of the current one. It
    /// stops at a boundary edge, and after [`MAX_HOPS`] crossings.
    pub(crate) fn walk(&self, start: SurfacePoint, step: [f64; 3]) -> SurfacePoint {
        let mut t = start.triangle;
        let mut b = start.barycentric;
        let mut step = step;
        for _ in 0..MAX_HOPS {
            let mut exit = None;
            let mut s_exit = 1.0;
            for k in 0..3 {
                if step[k] < 0.0 {
                    let s = (b[k] / -step[k]).max(0.0);
                    if s < s_exit {
                        s_exit = s;
                        exit = Some(k);
                    }
                }
            }
            let Some(k) = exit else {
                for i in 0..3 {
                    b[i] += step[i];
                }
                return SurfacePoint {
                    triangle: t,
                    barycentric: clamp_barycentric(b),
                };
            };
            for i in 0..3 {
                b[i] += s_exit * step[i];
            }
            b[k] = 0.0;
            b = clamp_barycentric(b);
            let rest = step.map(|c| (1.0 - s_exit) * c);
            let next = self.neighbours[t as usize][k];
            if next == NO_NEIGHBOUR {
                return SurfacePoint {
                    triangle: t,
                    barycentric: b,
                };
            }
            let (nb, nstep) = self.unfold(t, k, b, rest, next);
            t = next;
            b = nb;
            step = nstep;
        }
        SurfacePoint {
            triangle: t,
            barycentric: b,
        }
    }

    /// Carries a point on the edge of `t` opposite corner `k`, and a step, into triangle
    /// `next` across that edge: the two triangles are laid out in one plane on either side of
    /// the shared edge, and the step keeps its direction and length.
    fn unfold(
        &self,
        t: u32,
        k: usize,
        b: [f64; 3],
        step: [f64; 3],
        next: u32,
    ) -> ([f64; 3], [f64; 3]) {
        let here = self.triangles[t as usize];
        let there = self.triangles[next as usize];
        let (ka, kb) = ((k + 1) % 3, (k + 2) % 3);
        let (a, bv) = (here[ka], here[kb]);
        let la = there.iter().position(|&v| v == a).expect("shared edge");
        let lb = there.iter().position(|&v| v == bv).expect("shared edge");
        let lc = 3 - la - lb;
        let sq = |tri: u32, i: usize, j: usize| -> f64 {
            // Squared length of the edge between corners i and j of `tri`.
            let e = self.edge_sq[tri as usize];
            match (i.min(j), i.max(j)) {
                (0, 1) => e[0],
                (1, 2) => e[1],
                _ => e[2],
            }
        };
        let ab = sq(t, ka, kb);
        let length = ab.sqrt().max(f64::MIN_POSITIVE);
        // Layout: a at the origin, b at (L, 0), this triangle's third corner below the axis,
        // the next one's above.
        let place = |ac: f64, bc: f64| -> (f64, f64) {
            let x = (ac - bc + ab) / (2.0 * length);
            let y = (ac - x * x).max((1e-6 * length).powi(2)).sqrt();
            (x, y)
        };
        let (xc, yc) = place(sq(t, ka, k), sq(t, kb, k));
        let (xn, yn) = place(sq(next, la, lc), sq(next, lb, lc));
        let vx = step[kb] * length + step[k] * xc;
        let vy = -step[k] * yc;
        let mut nstep = [0.0; 3];
        nstep[lc] = vy / yn;
        nstep[lb] = (vx - nstep[lc] * xn) / length;
        nstep[la] = -nstep[lb] - nstep[lc];
        let mut nb = [0.0; 3];
        nb[la] = b[ka];
        nb[lb] = b[kb];
        (nb, nstep)
    }
}

/// Barycentric coordinates clipped to the triangle and renormalised.
fn clamp_barycentric(b: [f64; 3]) -> [f64; 3] {
    let c = b.map(|x| x.max(0.0));
    let sum: f64 = c.iter().sum();
    if sum > 0.0 {
        c.map(|x| x / sum)
    } else {
        [1.0 / 3.0; 3]
    }
}

pub(crate) fn check_square(d: ArrayView2<f64>) -> Result<(), GmdsError> {
    for ((i, j), &value) in d.indexed_iter() {
        let bad = !value.is_finite() || value < 0.0 || (i == j && value != 0.0);
        if bad || (value - d[[j, i]]).abs() > 1e-9 * value.max(1.0) {
            return Err(GmdsError::BadDistance { i, j, value });
        }
    }
    Ok(())
}

/// The triangle across each edge: across the edge opposite corner k of triangle t. Edges of
/// one triangle or of more than two have none.
fn neighbours(triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut edges: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[(k + 1) % 3], tri[(k + 2) % 3]);
            edges.push((a.min(b), a.max(b), t as u32, k as u8));
        }
    }
    edges.sort_unstable();
    let mut out = vec![[NO_NEIGHBOUR; 3]; triangles.len()];
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        if j - i == 2 {
            let (p, q) = (edges[i], edges[i + 1]);
            out[p.2 as usize][p.3 as usize] = q.2;
            out[q.2 as usize][q.3 as usize] = p.2;
        }
        i = j;
    }
    out
}

/// A test surface: an `n × n` grid with random heights, its straight-line distances as the
/// geodesic matrix (any metric will do for the solver's derivatives).
#[cfg(test)]
pub(crate) fn bumpy_grid(n: usize, rng: &mut mesh::SplitMix64) -> Model {
    let mesh = mesh::primitives::grid(n);
    let p: Vec<[f64; 3]> = mesh
        .positions()
        .iter()
        .map(|q| [q[0], q[1], 0.5 * rng.next_f64()])
        .collect();
    let d = ndarray::Array2::from_shape_fn((p.len(), p.len()), |(i, j)| {
        mesh::vec3::norm(mesh::vec3::sub(p[i], p[j]))
    });
    Model::new(p, mesh.triangles().to_vec(), d).unwrap()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use mesh::SplitMix64;

    /// A flat `n × n` grid model with exact Euclidean distances.
    pub(crate) fn flat(n: usize) -> Model {
        let mesh = mesh::primitives::grid(n);
        let p = mesh.positions().to_vec();
        let d = Array2::from_shape_fn((p.len(), p.len()), |(i, j)| {
            mesh::vec3::norm(mesh::vec3::sub(p[i], p[j]))
        });
        Model::new(p, mesh.triangles().to_vec(), d).unwrap()
    }

    /// The barycentric step that moves a point of triangle t by `(dx, dy)` in the plane.
    fn step_for(model: &Model, t: u32, dx: f64, dy: f64) -> [f64; 3] {
        let c = model.corners(t).map(|v| model.positions()[v as usize]);
        let (e1, e2) = (
            [c[1][0] - c[0][0], c[1][1] - c[0][1]],
            [c[2][0] - c[0][0], c[2][1] - c[0][1]],
        );
        let det = e1[0] * e2[1] - e1[1] * e2[0];
        let b1 = (dx * e2[1] - dy * e2[0]) / det;
        let b2 = (e1[0] * dy - e1[1] * dx) / det;
        [-b1 - b2, b1, b2]
    }

    #[test]
    fn straight_walks_across_a_flat_mesh_end_where_the_plane_says() {
        let model = flat(8);
        let mut rng = SplitMix64::new(3);
        for _ in 0..200 {
            let start = SurfacePoint {
                triangle: (rng.below(20) + 30) as u32,
                barycentric: [0.2, 0.3, 0.5],
            };
            let from = model.position(start);
            let (dx, dy) = (4.0 * rng.next_f64() - 2.0, 4.0 * rng.next_f64() - 2.0);
            let to = [from[0] + dx, from[1] + dy];
            if !(0.0..=7.0).contains(&to[0]) || !(0.0..=7.0).contains(&to[1]) {
                continue;
            }
            let end = model.walk(start, step_for(&model, start.triangle, dx, dy));
            let at = model.position(end);
            assert!(
                (at[0] - to[0]).abs() < 1e-9 && (at[1] - to[1]).abs() < 1e-9,
                "walked to {at:?}, expected {to:?}"
            );
        }
    }

    #[test]
    fn a_walk_stops_at_the_boundary() {
        let model = flat(4);
        let start = model.vertex_point(5);
        let end = model.walk(
            SurfacePoint {
                triangle: start.triangle,
                barycentric: [1.0 / 3.0; 3],
            },
            step_for(&model, start.triangle, -50.0, 0.0),
        );
        assert!(model.position(end)[0].abs() < 1e-9);
    }

    #[test]
    fn columns_are_columns_whether_or_not_the_matrix_is_exactly_symmetric() {
        let symmetric = flat(4);
        let mut d = symmetric.distances().to_owned();
        // Within the 1e-9 that `new` accepts, as fast marching's raw fields would be.
        d[[1, 6]] *= 1.0 + 1e-12;
        let asymmetric = Model::new(
            symmetric.positions().to_vec(),
            symmetric.triangles().to_vec(),
            d,
        )
        .unwrap();
        assert!(symmetric.transposed.is_none() && asymmetric.transposed.is_some());
        for model in [&symmetric, &asymmetric] {
            let d = model.distances();
            for v in 0..model.n_vertices() {
                let column: Vec<f64> = (0..model.n_vertices()).map(|u| d[[u, v]]).collect();
                assert_eq!(model.distance_column(v), column.as_slice());
            }
        }
    }

    #[test]
    fn bad_matrices_are_refused() {
        let mesh = mesh::primitives::grid(3);
        let p = mesh.positions().to_vec();
        let t = mesh.triangles().to_vec();
        assert!(matches!(
            Model::new(p.clone(), t.clone(), Array2::zeros((4, 4))),
            Err(GmdsError::DistanceShape { samples: 9, .. })
        ));
        let mut d = Array2::from_elem((9, 9), 1.0);
        d.diag_mut().fill(0.0);
        d[[2, 7]] = f64::INFINITY;
        assert_eq!(
            Model::new(p.clone(), t.clone(), d).unwrap_err(),
            GmdsError::BadDistance {
                i: 2,
                j: 7,
                value: f64::INFINITY
            }
        );
        let mut d = Array2::from_elem((9, 9), 1.0);
        d.diag_mut().fill(0.0);
        assert_eq!(
            Model::new(p, Vec::new(), d).unwrap_err(),
            GmdsError::NoTriangles
        );
    }
}
