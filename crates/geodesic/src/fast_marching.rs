//! Fast marching on triangulated surfaces (Kimmel and Sethian 1998).
//!
//! Vertices are accepted in order of their arrival time, as in Dijkstra's algorithm, but a vertex
//! is updated through each triangle it shares with two accepted vertices, so fronts cross
//! triangles instead of running along edges. Each triangle corner is a *stencil*: the target
//! vertex `u` and the two vertices `a`, `b` that update it, with the corner's geometry.
//!
//! Kimmel and Sethian's scheme is consistent only where the angle at `u` is not obtuse. An
//! obtuse corner is split by a virtual edge from `u` to a vertex `w` found by unfolding the
//! triangles beyond the opposite edge into the corner's plane, until a vertex falls in the
//! section where both new angles `(a, u, w)` and `(w, u, b)` are at most 90°; the corner is then
//! two stencils `(u; a, w)` and `(u; w, b)`. Where unfolding reaches a boundary or non-manifold
//! edge, or goes on too long, the obtuse corner is kept as it is.

use std::collections::BinaryHeap;

use mesh::{Mesh, vec3};

use crate::solver::{DistanceSolver, Entry, Stop};

/// How a stencil's target gets its arrival time from its two accepted vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TriangleUpdate {
    /// Kimmel and Sethian's: the linear function on the triangle that takes the two known
    /// values and has a unit gradient (a plane front), accepted when its characteristic comes
    /// from inside the triangle. The paper's scheme.
    Planar,
    /// A circular front: the virtual point source at distances `T_a`, `T_b` from the two known
    /// vertices in the unfolded plane, accepted when the straight ray from it to the target
    /// crosses the edge `ab`. Exact on flat meshes for a single source, and more accurate than
    /// the plane front near sources and on coarse meshes.
    PointSource,
}

/// Options of [`FastMarching`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastMarchingOptions {
    /// The update through a triangle.
    pub update: TriangleUpdate,
    /// Split obtuse corners by unfolding (Kimmel and Sethian); `false` keeps them as they are.
    pub unfold_obtuse: bool,
    /// How many triangles the unfolding of one corner may cross.
    pub max_unfold_steps: usize,
}

impl Default for FastMarchingOptions {
    fn default() -> Self {
        Self {
            update: TriangleUpdate::PointSource,
            unfold_obtuse: true,
            max_unfold_steps: 16,
        }
    }
}

impl FastMarchingOptions {
    /// Kimmel and Sethian's scheme as published: plane fronts with obtuse corners unfolded.
    pub fn kimmel_sethian() -> Self {
        Self {
            update: TriangleUpdate::Planar,
            ..Self::default()
        }
    }
}

/// One stencil as seen from one of its two updating vertices (`self`): when `self` is accepted,
/// `target` is updated along the edge from `self`, and through the triangle if `other` is
/// accepted too. Lengths are in mesh units; `cos`, `sin` are of the angle at `target`; `sin` is
/// zero for a degenerate corner, which updates along edges only.
#[derive(Debug, Clone, Copy)]
struct Link {
    target: u32,
    other: u32,
    l_self: f32,
    l_other: f32,
    cos: f32,
    sin: f32,
}

/// Statistics of the stencils, for reports and tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StencilCounts {
    /// Triangle corners.
    pub corners: usize,
    /// Corners with an angle above 90°.
    pub obtuse: usize,
    /// Obtuse corners split by a virtual edge.
    pub unfolded: usize,
}

/// Fast marching distances on one mesh, with its stencils built once.
#[derive(Debug, Clone)]
pub struct FastMarching {
    n_vertices: usize,
    /// Links watched by vertex `v`: `links[offsets[v]..offsets[v + 1]]`.
    offsets: Vec<u32>,
    links: Vec<Link>,
    options: FastMarchingOptions,
    counts: StencilCounts,
}

/// A stencil before it is split into its two links.
struct Stencil {
    target: u32,
    a: u32,
    b: u32,
    la: f64,
    lb: f64,
    cos: f64,
}

impl FastMarching {
    /// A solver on `mesh` with the default options (point-source updates, obtuse corners
    /// unfolded).
    pub fn new(mesh: &Mesh) -> Self {
        Self::with_options(mesh, FastMarchingOptions::default())
    }

    /// A solver on `mesh` with `options`.
    pub fn with_options(mesh: &Mesh, options: FastMarchingOptions) -> Self {
        let edge_faces = EdgeFaces::new(mesh);
        let mut stencils = Vec::with_capacity(3 * mesh.n_triangles());
        let mut counts = StencilCounts::default();
        for (t, &tri) in mesh.triangles().iter().enumerate() {
            for corner in 0..3 {
                let u = tri[corner];
                let a = tri[(corner + 1) % 3];
                let b = tri[(corner + 2) % 3];
                let pu = mesh.position(u as usize);
                let ea = vec3::sub(mesh.position(a as usize), pu);
                let eb = vec3::sub(mesh.position(b as usize), pu);
                let (la, lb) = (vec3::norm(ea), vec3::norm(eb));
                let cos = if la > 0.0 && lb > 0.0 {
                    (vec3::dot(ea, eb) / (la * lb)).clamp(-1.0, 1.0)
                } else {
                    1.0
                };
                counts.corners += 1;
                let whole = Stencil {
                    target: u,
                    a,
                    b,
                    la,
                    lb,
                    cos,
                };
                if cos >= 0.0 {
                    stencils.push(whole);
                    continue;
                }
                counts.obtuse += 1;
                let split = if options.unfold_obtuse {
                    edge_faces.unfold(mesh, t, &whole, options.max_unfold_steps)
                } else {
                    None
                };
                match split {
                    Some((w, pw)) => {
                        counts.unfolded += 1;
                        let lw = (pw[0] * pw[0] + pw[1] * pw[1]).sqrt();
                        // In the corner's plane a = (la, 0) and b = lb (cos θ, sin θ).
                        let pb = [lb * cos, lb * (1.0 - cos * cos).max(0.0).sqrt()];
                        let cos_aw = pw[0] / lw;
                        let cos_wb = (pw[0] * pb[0] + pw[1] * pb[1]) / (lw * lb);
                        stencils.push(Stencil {
                            target: u,
                            a,
                            b: w,
                            la,
                            lb: lw,
                            cos: cos_aw.clamp(-1.0, 1.0),
                        });
                        stencils.push(Stencil {
                            target: u,
                            a: w,
                            b,
                            la: lw,
                            lb,
                            cos: cos_wb.clamp(-1.0, 1.0),
                        });
                    }
                    None => stencils.push(whole),
                }
            }
        }
        let n = mesh.n_vertices();
        let mut offsets = vec![0u32; n + 1];
        for s in &stencils {
            offsets[s.a as usize + 1] += 1;
            offsets[s.b as usize + 1] += 1;
        }
        for v in 0..n {
            offsets[v + 1] += offsets[v];
        }
        let mut fill = offsets.clone();
        let empty = Link {
            target: 0,
            other: 0,
            l_self: 0.0,
            l_other: 0.0,
            cos: 0.0,
            sin: 0.0,
        };
        let mut links = vec![empty; offsets[n] as usize];
        for s in &stencils {
            let sin = (1.0 - s.cos * s.cos).max(0.0).sqrt();
            // A corner too flat to carry a front updates along its edges only.
            let sin = if sin > 1e-9 { sin } else { 0.0 };
            for (me, other, l_self, l_other) in [(s.a, s.b, s.la, s.lb), (s.b, s.a, s.lb, s.la)] {
                let slot = &mut fill[me as usize];
                links[*slot as usize] = Link {
                    target: s.target,
                    other,
                    l_self: l_self as f32,
                    l_other: l_other as f32,
                    cos: s.cos as f32,
                    sin: sin as f32,
                };
                *slot += 1;
            }
        }
        Self {
            n_vertices: n,
            offsets,
            links,
            options,
            counts,
        }
    }

    /// The options it was built with.
    pub fn options(&self) -> FastMarchingOptions {
        self.options
    }

    /// How many corners were obtuse and how many of those were unfolded.
    pub fn stencil_counts(&self) -> StencilCounts {
        self.counts
    }

    /// The marching loop. `values` starts as an upper bound (infinity, or an existing field) and
    /// is lowered; only vertices whose value drops are accepted, and they are appended to
    /// `accepted_order` if given. With an early stop, vertices not accepted get infinity.
    fn march(
        &self,
        sources: &[usize],
        stop: &Stop,
        values: &mut [f64],
        mut accepted_order: Option<&mut Vec<usize>>,
    ) {
        let n = self.n_vertices;
        let mut accepted = vec![false; n];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            assert!(s < n, "source {s} out of range ({n} vertices)");
            values[s] = 0.0;
            heap.push(Entry {
                distance: 0.0,
                vertex: s as u32,
            });
        }
        let mut is_target = vec![false; if stop.targets.is_empty() { 0 } else { n }];
        for &t in stop.targets {
            is_target[t] = true;
        }
        let mut targets_left = is_target.iter().filter(|&&f| f).count();
        let point_source = self.options.update == TriangleUpdate::PointSource;
        while let Some(Entry { distance, vertex }) = heap.pop() {
            let v = vertex as usize;
            if accepted[v] || distance > values[v] {
                continue; // stale entry
            }
            if distance > stop.max_distance {
                break;
            }
            accepted[v] = true;
            if let Some(order) = accepted_order.as_deref_mut() {
                order.push(v);
            }
            if !is_target.is_empty() && is_target[v] {
                is_target[v] = false;
                targets_left -= 1;
                if targets_left == 0 {
                    break;
                }
            }
            let range = self.offsets[v] as usize..self.offsets[v + 1] as usize;
            for link in &self.links[range] {
                let u = link.target as usize;
                if accepted[u] {
                    continue;
                }
                let mut candidate = distance + f64::from(link.l_self);
                let other = link.other as usize;
                if accepted[other] && link.sin > 0.0 {
                    let through = if point_source {
                        point_source_update(link, distance, values[other])
                    } else {
                        planar_update(link, distance, values[other])
                    };
                    candidate = candidate.min(through);
                }
                if candidate < values[u] {
                    values[u] = candidate;
                    heap.push(Entry {
                        distance: candidate,
                        vertex: u as u32,
                    });
                }
            }
        }
        if stop.max_distance.is_finite() || !stop.targets.is_empty() {
            for (v, d) in values.iter_mut().enumerate() {
                if !accepted[v] {
                    *d = f64::INFINITY;
                }
            }
        }
    }
}

/// Kimmel and Sethian's update: the target's value `t` such that the linear interpolant of
/// `(t_self, t_other, t)` on the corner has a unit gradient, if its characteristic enters through
/// the corner; infinity otherwise (the edge updates then apply).
fn planar_update(link: &Link, t_self: f64, t_other: f64) -> f64 {
    // Corner frame: target at the origin, self at A = (l1, 0), other at B = l2 (cos, sin).
    // With M = [A; B] and Q = (M Mᵀ)⁻¹, the gradient is g = M⁻¹ (d - t 1) for d = (t_self,
    // t_other); |g| = 1 is a quadratic in t, solved relative to t_self for accuracy.
    let (l1, l2, c, s) = (
        f64::from(link.l_self),
        f64::from(link.l_other),
        f64::from(link.cos),
        f64::from(link.sin),
    );
    let s2 = s * s;
    let q11 = 1.0 / (l1 * l1 * s2);
    let q22 = 1.0 / (l2 * l2 * s2);
    let q12 = -c / (l1 * l2 * s2);
    let delta = t_other - t_self;
    let qa = q11 + 2.0 * q12 + q22;
    let qb = (q12 + q22) * delta;
    let qc = q22 * delta * delta - 1.0;
    let discriminant = qb * qb - qa * qc;
    if discriminant < 0.0 {
        return f64::INFINITY;
    }
    let t = (qb + discriminant.sqrt()) / qa;
    // Upwind: -g = α A + β B with α, β >= 0, where (α, β) = Q (t 1 - d).
    let alpha = q11 * t + q12 * (t - delta);
    let beta = q12 * t + q22 * (t - delta);
    if t >= delta && t >= 0.0 && alpha >= 0.0 && beta >= 0.0 {
        t_self + t
    } else {
        f64::INFINITY
    }
}

/// The point-source update: the virtual source S at distance `t_self` from A and `t_other` from
/// B on the far side of AB; the target's value is |S| if the segment from S to the target
/// crosses AB, infinity otherwise.
fn point_source_update(link: &Link, t_self: f64, t_other: f64) -> f64 {
    let (l1, l2, c, s) = (
        f64::from(link.l_self),
        f64::from(link.l_other),
        f64::from(link.cos),
        f64::from(link.sin),
    );
    let (ax, ay) = (l1, 0.0);
    let (bx, by) = (l2 * c, l2 * s);
    let (ex, ey) = (bx - ax, by - ay);
    let len = (ex * ex + ey * ey).sqrt();
    let x = ((t_self - t_other) * (t_self + t_other) + len * len) / (2.0 * len);
    let h2 = (t_self - x) * (t_self + x);
    if h2 < 0.0 {
        return f64::INFINITY;
    }
    let h = h2.sqrt();
    let (ux, uy) = (ex / len, ey / len);
    // The normal of AB pointing away from the target (the origin): (uy, -ux) since B is
    // counter-clockwise of A.
    let (sx, sy) = (ax + x * ux + h * uy, ay + x * uy - h * ux);
    // S must lie in the corner's cone: between the rays to A and to B.
    let cross_a = ax * sy - ay * sx;
    let cross_b = sx * by - sy * bx;
    if cross_a >= 0.0 && cross_b >= 0.0 {
        (sx * sx + sy * sy).sqrt()
    } else {
        f64::INFINITY
    }
}

impl DistanceSolver for FastMarching {
    fn n_vertices(&self) -> usize {
        self.n_vertices
    }

    fn distances(&self, sources: &[usize], stop: &Stop) -> Vec<f64> {
        let mut values = vec![f64::INFINITY; self.n_vertices];
        self.march(sources, stop, &mut values, None);
        values
    }

    fn lower_field(&self, source: usize, field: &mut [f64], lowered: &mut Vec<usize>) {
        // Only vertices whose value drops are accepted and spread the front: the region nearer
        // to `source` than to the field's own sources. On its border a triangle update mixes the
        // new front with the old field only from the new side, so values there may stay a
        // little above a fresh multi-source march.
        self.march(&[source], &Stop::NEVER, field, Some(lowered));
    }
}

/// For each undirected edge, the triangles that contain it: sorted `(edge, triangle)` pairs.
struct EdgeFaces {
    entries: Vec<([u32; 2], u32)>,
}

impl EdgeFaces {
    fn new(mesh: &Mesh) -> Self {
        let mut entries = Vec::with_capacity(3 * mesh.n_triangles());
        for (t, &[a, b, c]) in mesh.triangles().iter().enumerate() {
            for (p, q) in [(a, b), (b, c), (c, a)] {
                entries.push(([p.min(q), p.max(q)], t as u32));
            }
        }
        entries.sort_unstable();
        Self { entries }
    }

    /// The triangles on edge `{p, q}`.
    fn faces(&self, p: u32, q: u32) -> &[([u32; 2], u32)] {
        let key = [p.min(q), p.max(q)];
        let start = self.entries.partition_point(|e| e.0 < key);
        let end = start + self.entries[start..].partition_point(|e| e.0 == key);
        &self.entries[start..end]
    }

    /// Kimmel and Sethian's unfolding of the obtuse corner `stencil` of triangle `t`: the first
    /// vertex, with its position in the corner's plane, that falls in the section of directions
    /// making angles of at most 90° with both corner edges.
    fn unfold(
        &self,
        mesh: &Mesh,
        t: usize,
        stencil: &Stencil,
        max_steps: usize,
    ) -> Option<(u32, [f64; 2])> {
        let (la, lb, cos) = (stencil.la, stencil.lb, stencil.cos);
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        if la == 0.0 || lb == 0.0 || sin < 1e-9 {
            return None;
        }
        // Corner frame: u at the origin, a = (la, 0), b = lb (cos θ, sin θ), θ > 90°. The
        // section lies between the direction at θ - 90°, (sin θ, -cos θ), and the one at 90°.
        let lower = [sin, -cos];
        let cross = |p: [f64; 2], q: [f64; 2]| p[0] * q[1] - p[1] * q[0];
        let in_section = |p: [f64; 2]| cross(lower, p) >= 0.0 && p[0] >= 0.0;
        // The current edge (p below the section, q above it), the triangle behind it, and the
        // position of that triangle's third vertex.
        let (mut p, mut pp) = (stencil.a, [la, 0.0]);
        let (mut q, mut pq) = (stencil.b, [lb * cos, lb * sin]);
        let mut behind = t as u32;
        let mut behind_point = [0.0, 0.0];
        for _ in 0..max_steps {
            let faces = self.faces(p, q);
            if faces.len() != 2 {
                return None; // boundary or non-manifold edge
            }
            let next = if faces[0].1 == behind {
                faces[1].1
            } else {
                faces[0].1
            };
            let tri = mesh.triangles()[next as usize];
            let r = *tri.iter().find(|&&x| x != p && x != q)?;
            if r == stencil.target {
                return None;
            }
            let pr = place(
                pp,
                pq,
                vec3::distance(mesh.position(p as usize), mesh.position(r as usize)),
                vec3::distance(mesh.position(q as usize), mesh.position(r as usize)),
                behind_point,
            )?;
            if in_section(pr) {
                return Some((r, pr));
            }
            behind = next;
            if cross(lower, pr) < 0.0 {
                behind_point = pp;
                (p, pp) = (r, pr);
            } else {
                behind_point = pq;
                (q, pq) = (r, pr);
            }
        }
        None
    }
}

/// The point at distances `dp` from `p` and `dq` from `q` on the side of line `pq` away from
/// `away`; `None` if the distances violate the triangle inequality or `p = q`.
fn place(p: [f64; 2], q: [f64; 2], dp: f64, dq: f64, away: [f64; 2]) -> Option<[f64; 2]> {
    let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
    let len = (ex * ex + ey * ey).sqrt();
    if len == 0.0 {
        return None;
    }
    let x = (dp * dp - dq * dq + len * len) / (2.0 * len);
    let h2 = dp * dp - x * x;
    if h2 < 0.0 {
        return None;
    }
    let (ux, uy) = (ex / len, ey / len);
    let (nx, ny) = (-uy, ux);
    let side = (away[0] - p[0]) * nx + (away[1] - p[1]) * ny;
    let h = if side > 0.0 { -h2.sqrt() } else { h2.sqrt() };
    Some([p[0] + x * ux + h * nx, p[1] + x * uy + h * ny])
}
