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

use mesh::{Mesh, vec3};

use crate::heap::IndexedHeap;
use crate::solver::{DistanceSolver, Stop};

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

/// A triangle (real, or virtual from unfolding) as seen from one of its vertices `v`: when `v`
/// is accepted, `p` and `q` are updated along their edges from `v`, and through the triangle if
/// the third vertex is accepted too, each only if its corner is a stencil (the top bit of the
/// index says so: an obtuse corner that was unfolded is not). Lengths are in mesh units, in
/// single precision to keep the entries small.
///
/// `at_p` is `p` in the frame of the edge from `v` to `q` (v at the origin, q at `(vq, 0)`, p
/// below the axis), and `at_q` is `q` in the frame of the edge from `v` to `p`: with them, an
/// update needs no trigonometry. A second coordinate of zero marks a degenerate corner, which
/// updates along its edge only.
#[derive(Debug, Clone, Copy)]
struct Fan {
    p: u32,
    q: u32,
    vp: f32,
    vq: f32,
    pq: f32,
    at_p: [f32; 2],
    at_q: [f32; 2],
}

impl Fan {
    /// `target`'s position in the frame of the edge from `v` (origin) to a vertex at distance
    /// `base` along the axis, given its distances `to_v` and `to_other` from the two; the second
    /// coordinate is negative, or zero for a degenerate corner.
    fn frame(base: f64, to_v: f64, to_other: f64) -> [f32; 2] {
        if base <= 0.0 {
            return [0.0, 0.0];
        }
        let x = (base * base + to_v * to_v - to_other * to_other) / (2.0 * base);
        let y2 = to_v * to_v - x * x;
        let y = if y2 > 1e-18 * to_v * to_v {
            -y2.sqrt()
        } else {
            0.0
        };
        [x as f32, y as f32]
    }
}

/// The top bit of [`Fan::p`] and [`Fan::q`]: this corner is updated through the triangle.
const UPDATES: u32 = 1 << 31;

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
    /// The mesh vertex at each internal position, and each mesh vertex's internal position.
    order: Vec<u32>,
    rank: Vec<u32>,
    /// The triangles around vertex `v`: `fans[offsets[v]..offsets[v + 1]]`.
    offsets: Vec<u32>,
    fans: Vec<Fan>,
    options: FastMarchingOptions,
    counts: StencilCounts,
}

/// A stencil: `target` updated from `a` and `b`, at distances `la`, `lb`, with the angle at
/// `target` between them.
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
    pub fn with_options(original: &Mesh, options: FastMarchingOptions) -> Self {
        // The march runs on the vertices renumbered along a space-filling curve, so that
        // neighbours in space sit near each other in memory; results come back in the mesh's
        // own numbering.
        let order = morton_order(original);
        let mut rank = vec![0u32; order.len()];
        for (internal, &v) in order.iter().enumerate() {
            rank[v as usize] = internal as u32;
        }
        let mesh = &Mesh::new(
            order
                .iter()
                .map(|&v| original.position(v as usize))
                .collect(),
            original
                .triangles()
                .iter()
                .map(|t| t.map(|x| rank[x as usize]))
                .collect(),
        )
        .expect("a renumbered mesh keeps its invariants");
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
        assert!(n < UPDATES as usize, "too many vertices for fast marching");
        // Each stencil seen from each of its two updating vertices, keyed by that vertex and the
        // triangle's other two; entries of one triangle merge their flags.
        let mut seen: Vec<(u32, u32, u32, Fan)> = Vec::with_capacity(2 * stencils.len());
        for s in &stencils {
            let ab = (s.la * s.la + s.lb * s.lb - 2.0 * s.la * s.lb * s.cos)
                .max(0.0)
                .sqrt();
            for (v, other, lv, lo) in [(s.a, s.b, s.la, s.lb), (s.b, s.a, s.lb, s.la)] {
                // v, the target p = s.target and q = other: vp = lv, vq = ab, pq = lo.
                let fan = Fan {
                    p: s.target | UPDATES,
                    q: other,
                    vp: lv as f32,
                    vq: ab as f32,
                    pq: lo as f32,
                    at_p: Fan::frame(ab, lv, lo),
                    at_q: Fan::frame(lv, ab, lo),
                };
                seen.push((v, s.target.min(other), s.target.max(other), fan));
            }
        }
        seen.sort_unstable_by_key(|&(v, lo, hi, _)| (v, lo, hi));
        let mut offsets = vec![0u32; n + 1];
        let mut fans: Vec<Fan> = Vec::with_capacity(seen.len());
        let mut last_key = None;
        for &(v, lo, hi, fan) in &seen {
            if last_key == Some((v, lo, hi)) {
                let merged = fans.last_mut().expect("merged into the previous entry");
                // Same triangle: set the flag of this entry's target on the matching corner.
                if merged.p & !UPDATES == fan.p & !UPDATES {
                    merged.p |= UPDATES;
                } else {
                    merged.q |= UPDATES;
                }
                continue;
            }
            last_key = Some((v, lo, hi));
            offsets[v as usize + 1] += 1;
            fans.push(fan);
        }
        for v in 0..n {
            offsets[v + 1] += offsets[v];
        }
        Self {
            n_vertices: n,
            order,
            rank,
            offsets,
            fans,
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

    /// The marching loop, on internal vertex numbers (`values` is in internal order; `sources`,
    /// `stop` and `accepted_order` are in the mesh's). `values` starts as an upper bound
    /// (infinity, or an existing field) and is lowered; only vertices whose value drops are
    /// accepted, and they are appended to `accepted_order` if given. With an early stop,
    /// vertices not accepted get infinity.
    ///
    /// `LOWERING` says whether `values` may hold an existing field (finite values that are in
    /// no heap); a march from infinity passes `false` and skips that test, since there every
    /// finite value it has not accepted is in its heap.
    fn march<const LOWERING: bool>(
        &self,
        sources: &[usize],
        stop: &Stop,
        values: &mut [f64],
        mut accepted_order: Option<&mut Vec<usize>>,
    ) {
        let n = self.n_vertices;
        // An accepted vertex holds its value negated (the source -0.0): one array to read per
        // vertex instead of two, which matters because the march is bound by memory latency.
        let accepted = |x: f64| x.is_sign_negative();
        let mut heap = IndexedHeap::new(n);
        for &s in sources {
            assert!(s < n, "source {s} out of range ({n} vertices)");
            let s = self.rank[s] as usize;
            values[s] = 0.0;
            heap.push_or_decrease(s as u32, 0.0);
        }
        let mut is_target = vec![false; if stop.targets.is_empty() { 0 } else { n }];
        for &t in stop.targets {
            is_target[self.rank[t] as usize] = true;
        }
        let mut targets_left = is_target.iter().filter(|&&f| f).count();
        let point_source = self.options.update == TriangleUpdate::PointSource;
        while let Some((distance, vertex)) = heap.pop() {
            let v = vertex as usize;
            if distance > stop.max_distance {
                break;
            }
            values[v] = -distance;
            if let Some(order) = accepted_order.as_deref_mut() {
                order.push(self.order[v] as usize);
            }
            if !is_target.is_empty() && is_target[v] {
                is_target[v] = false;
                targets_left -= 1;
                if targets_left == 0 {
                    break;
                }
            }
            let range = self.offsets[v] as usize..self.offsets[v + 1] as usize;
            // The next vertex to be accepted is the heap's top unless an update below
            // overtakes it: reading its first triangle now starts the fetch of its entries
            // from memory while this vertex's are worked on.
            if let Some(next) = heap.peek() {
                let start = self.offsets[next as usize] as usize;
                std::hint::black_box(self.fans.get(start).map(|fan| fan.p));
            }
            for fan in &self.fans[range] {
                let (p, q) = (fan.p & !UPDATES, fan.q & !UPDATES);
                let (vp, vq, pq) = (f64::from(fan.vp), f64::from(fan.vq), f64::from(fan.pq));
                for (target, flag, other, to_v, base, at) in [
                    (p, fan.p, q, vp, vq, fan.at_p),
                    (q, fan.q, p, vq, vp, fan.at_q),
                ] {
                    if flag & UPDATES == 0 {
                        continue;
                    }
                    let u = target as usize;
                    let current = values[u];
                    if accepted(current) {
                        continue;
                    }
                    let mut candidate = distance + to_v;
                    // The other vertex is known if accepted in this march, or (lowering a
                    // field) if it holds a value of the field that this march has not
                    // touched: then the update mixes the two fronts as a multi-source march
                    // would.
                    let t_other = values[other as usize];
                    let known = if accepted(t_other) {
                        Some(-t_other)
                    } else if LOWERING && t_other.is_finite() && !heap.contains(other) {
                        Some(t_other)
                    } else {
                        None
                    };
                    if let (Some(t_other), true) = (known, at[1] < 0.0) {
                        let corner = Corner {
                            base,
                            to_other: pq,
                            x: f64::from(at[0]),
                            y: f64::from(at[1]),
                        };
                        let bound = candidate.min(current);
                        let through = if point_source {
                            point_source_update(&corner, distance, t_other, bound)
                        } else {
                            planar_update(&corner, to_v, distance, t_other)
                        };
                        candidate = candidate.min(through);
                    }
                    if candidate < current {
                        values[u] = candidate;
                        heap.push_or_decrease(target, candidate);
                    }
                }
            }
        }
        let stopped_early = stop.max_distance.is_finite() || !stop.targets.is_empty();
        for d in values.iter_mut() {
            if accepted(*d) {
                *d = -*d;
            } else if stopped_early {
                *d = f64::INFINITY;
            }
        }
    }
}

/// A stencil's corner seen from the edge between its two known vertices: `v` (being accepted)
/// at the origin, the other at `(base, 0)`, and the target at `(x, y)` with `y < 0`;
/// `to_other` is the target's distance from the other vertex.
struct Corner {
    base: f64,
    to_other: f64,
    x: f64,
    y: f64,
}

/// Kimmel and Sethian's update: the target's value `t` such that the linear interpolant of
/// `(t_v, t_other, t)` on the corner has a unit gradient, if its characteristic enters through
/// the corner; infinity otherwise (the edge updates then apply).
fn planar_update(corner: &Corner, to_v: f64, t_v: f64, t_other: f64) -> f64 {
    // Target frame: target at the origin, v at A, the other at B; with M = [A; B] and
    // Q = (M Mᵀ)⁻¹, the gradient is g = M⁻¹ (d - t 1) for d = (t_v, t_other); |g| = 1 is a
    // quadratic in t, solved relative to t_v for accuracy.
    let (ax, ay) = (-corner.x, -corner.y);
    let (bx, by) = (corner.base - corner.x, -corner.y);
    let (aa, ab, bb) = (ax * ax + ay * ay, ax * bx + ay * by, bx * bx + by * by);
    let det = aa * bb - ab * ab;
    if det <= 0.0 || to_v <= 0.0 || corner.to_other <= 0.0 {
        return f64::INFINITY;
    }
    let (q11, q12, q22) = (bb / det, -ab / det, aa / det);
    let delta = t_other - t_v;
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
        t_v + t
    } else {
        f64::INFINITY
    }
}

/// The point-source update: the virtual source S at distance `t_v` from v and `t_other` from
/// the other vertex, on the far side of their edge from the target; the target's value is
/// |S - target| if the segment from S to the target crosses the edge, infinity otherwise (and
/// infinity when it would not beat `bound`, which saves the square root).
fn point_source_update(corner: &Corner, t_v: f64, t_other: f64, bound: f64) -> f64 {
    let base = corner.base;
    let sx = ((t_v - t_other) * (t_v + t_other) + base * base) / (2.0 * base);
    let h2 = (t_v - sx) * (t_v + sx);
    if h2 < 0.0 {
        return f64::INFINITY;
    }
    let sy = h2.sqrt();
    // The segment from S = (sx, sy) to the target (x, y < 0) meets the axis at
    // sx + (x - sx) sy / (sy - y), which must lie in [0, base].
    let (x, y) = (corner.x, corner.y);
    let crossing = x * sy - sx * y;
    if crossing < 0.0 || crossing > base * (sy - y) {
        return f64::INFINITY;
    }
    let squared = (sx - x) * (sx - x) + (sy - y) * (sy - y);
    if squared >= bound * bound {
        return f64::INFINITY;
    }
    squared.sqrt()
}

impl DistanceSolver for FastMarching {
    fn n_vertices(&self) -> usize {
        self.n_vertices
    }

    fn distances(&self, sources: &[usize], stop: &Stop) -> Vec<f64> {
        let mut values = vec![f64::INFINITY; self.n_vertices];
        self.march::<false>(sources, stop, &mut values, None);
        self.rank.iter().map(|&i| values[i as usize]).collect()
    }

    fn lower_field(&self, source: usize, field: &mut [f64], lowered: &mut Vec<usize>) {
        // Only vertices whose value drops are accepted and spread the front: the region nearer
        // to `source` than to the field's own sources. On its border, triangle updates combine
        // the new front with the field's untouched values, as a multi-source march would.
        let mut values: Vec<f64> = self.order.iter().map(|&v| field[v as usize]).collect();
        let first = lowered.len();
        self.march::<true>(&[source], &Stop::NEVER, &mut values, Some(lowered));
        for &v in &lowered[first..] {
            field[v] = values[self.rank[v] as usize];
        }
    }
}

/// The vertices of `mesh` sorted along a Morton (Z-order) curve through its bounding box.
fn morton_order(mesh: &Mesh) -> Vec<u32> {
    let bounds = mesh.bounding_box();
    let extent = (0..3)
        .map(|k| bounds.max[k] - bounds.min[k])
        .fold(0.0, f64::max);
    let scale = if extent > 0.0 { 1023.0 / extent } else { 0.0 };
    let key = |v: usize| -> u32 {
        let p = mesh.position(v);
        let mut code = 0u32;
        let cells = [0, 1, 2].map(|k| ((p[k] - bounds.min[k]) * scale) as u32);
        for bit in (0..10).rev() {
            for c in cells {
                code = (code << 1) | ((c >> bit) & 1);
            }
        }
        code
    };
    let mut order: Vec<u32> = (0..mesh.n_vertices() as u32).collect();
    order.sort_by_key(|&v| (key(v as usize), v));
    order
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
