//! The model Ŷ: its sample points and the triangles between them, prepared for the closest-point
//! queries of the extrinsic term (eqs. 28–29).

use kiddo::{KdTree, SquaredEuclidean};
use mesh::vec3;

use crate::error::JointError;

/// How y*_i, the model point that z_i is pulled towards, is found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClosestPoint {
    /// The exact closest point on the model's triangles: d(z_i, Ŷ) of eq. 19 is the
    /// distance to the discretised surface, which this is.
    Surface,
    /// The paper's rule (section 4.2): the average of the `k` nearest model points weighted in
    /// inverse proportion to their distance. It collapses onto single samples as z_i nears one,
    /// so d_ext then measures the distance to M points rather than to the surface.
    InverseDistance {
        /// Nearest points averaged (at least 1).
        k: usize,
    },
    /// The exact closest point among the model's triangles that face the way the deformed
    /// probe faces at z_i, their normals less than 90° apart once the whole probe's orientation
    /// is known (default): a probe folded over to lie on the model is pulled to the side of the
    /// model it faces, so a fold pays a misfit. Where no triangle faces that way, `Surface`'s
    /// point.
    Facing,
}

impl ClosestPoint {
    /// The config name: `"surface"` or `"inverse-distance"`.
    pub fn name(&self) -> &'static str {
        match self {
            ClosestPoint::Surface => "surface",
            ClosestPoint::InverseDistance { .. } => "inverse-distance",
            ClosestPoint::Facing => "facing",
        }
    }
}

/// The closest point on a model's triangles and where it lies: `point` is `Σ weights[c] ·
/// points[corners[c]]` (a vertex repeats its index with weights 1, 0, 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Nearest {
    pub point: [f64; 3],
    /// The triangle's unit normal where the point is inside it (not on an edge or corner).
    pub normal: Option<[f64; 3]>,
    pub corners: [u32; 3],
    pub weights: [f64; 3],
}

#[derive(Debug)]
/// A model surface: M points and their triangles, with k-d trees of the points and of the
/// triangles' centres.
pub struct Model {
    points: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    /// The points on some triangle, by index.
    surface: Vec<u32>,
    /// The points on a triangle, one per position (kiddo's buckets cannot hold more than 32
    /// items at one position).
    point_tree: KdTree<f64, 3>,
    /// Triangles no larger than `small_radius` around their centre, by centre: an item is an
    /// index into `small_groups`, the triangles of one centre.
    small_tree: KdTree<f64, 3>,
    small_groups: Vec<Vec<u32>>,
    small_radius: f64,
    /// Each triangle's radius about its centre (the mean of its corners).
    radii: Vec<f64>,
    /// The rest (long bridges, slivers): tested on every query.
    large: Vec<u32>,
    /// Each triangle's unit normal (zero for a degenerate one), by its corners' order.
    normals: Vec<[f64; 3]>,
    /// Each point's area-weighted normal (unit, or zero off the surface).
    point_normals: Vec<[f64; 3]>,
    /// The bounding box's diagonal: no search needs to reach further than it.
    extent: f64,
}

impl Model {
    /// A model of `points` (mesh units) and `triangles` (indices into `points`; at least one).
    pub fn new(points: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Self, JointError> {
        if triangles.is_empty() {
            return Err(JointError::Empty("the model has no triangles"));
        }
        let n = points.len();
        if let Some(index) = points.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
            return Err(JointError::NotFinite {
                what: "model point",
                index,
            });
        }
        if let Some(&v) = triangles.iter().flatten().find(|&&v| v as usize >= n) {
            return Err(JointError::Index {
                what: "model's triangles",
                index: v as usize,
                n_points: n,
            });
        }
        let mut on_surface = vec![false; n];
        for &v in triangles.iter().flatten() {
            on_surface[v as usize] = true;
        }
        // Coincident points are one point to a closest-point query: the first stands for all.
        let coincident = mesh::Coincident::of(&points);
        let mut point_tree = KdTree::new();
        let mut in_tree = vec![false; coincident.first.len()];
        for v in (0..n).filter(|&v| on_surface[v]) {
            let g = coincident.group[v];
            if !in_tree[g] {
                in_tree[g] = true;
                point_tree.add(&points[v], v as u64);
            }
        }
        let spheres: Vec<([f64; 3], f64)> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| points[v as usize]);
                let centre = vec3::scale(vec3::add(vec3::add(a, b), c), 1.0 / 3.0);
                let radius = [a, b, c]
                    .iter()
                    .map(|&p| vec3::distance(p, centre))
                    .fold(0.0, f64::max);
                (centre, radius)
            })
            .collect();
        // Triangles up to four times the median size go in the tree; a sample mesh has few
        // larger ones (bridges of welds, slivers), and testing those always keeps queries exact
        // without widening every search to the largest triangle.
        let radii: Vec<f64> = spheres.iter().map(|s| s.1).collect();
        let mut sorted = radii.clone();
        sorted.sort_by(f64::total_cmp);
        let small_radius = 4.0 * sorted[sorted.len() / 2];
        let (small, large): (Vec<u32>, Vec<u32>) =
            (0..triangles.len() as u32).partition(|&t| spheres[t as usize].1 <= small_radius);
        let centres: Vec<[f64; 3]> = small.iter().map(|&t| spheres[t as usize].0).collect();
        let coincident = mesh::Coincident::of(&centres);
        let mut small_groups = vec![Vec::new(); coincident.first.len()];
        for (k, &t) in small.iter().enumerate() {
            small_groups[coincident.group[k]].push(t);
        }
        let mut small_tree = KdTree::new();
        for (g, &k) in coincident.first.iter().enumerate() {
            small_tree.add(&centres[k], g as u64);
        }
        let surface = (0..n as u32).filter(|&v| on_surface[v as usize]).collect();
        let normals: Vec<[f64; 3]> = triangles
            .iter()
            .map(|t| unit(triangle_normal(t.map(|v| points[v as usize]))))
            .collect();
        let point_normals = vertex_normals(&points, &triangles);
        let extent = mesh::BoundingBox::of(&points).diagonal();
        Ok(Self {
            points,
            triangles,
            surface,
            point_tree,
            small_tree,
            small_groups,
            small_radius,
            radii,
            large,
            normals,
            point_normals,
            extent,
        })
    }

    /// The model's points, M.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// Its triangles.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The points that lie on a triangle (all of a sample mesh's), in index order: the model's
    /// side of the two-sided extrinsic term.
    pub(crate) fn surface_points(&self) -> impl Iterator<Item = &[f64; 3]> {
        self.surface.iter().map(|&v| &self.points[v as usize])
    }

    /// y* for the point `z` by `rule` (`Facing`, knowing no probe here, as `Surface`).
    pub fn closest(&self, z: [f64; 3], rule: ClosestPoint) -> [f64; 3] {
        self.target(z, rule, [0.0; 3]).0
    }

    /// y* and, where it lies inside a triangle (so that `z − y*` is along its normal), that
    /// triangle's unit normal: the tangent plane of the point-to-plane misfit.
    /// `facing` is the deformed probe's (oriented) normal at z, which `Facing` needs.
    pub(crate) fn target(
        &self,
        z: [f64; 3],
        rule: ClosestPoint,
        facing: [f64; 3],
    ) -> ([f64; 3], Option<[f64; 3]>) {
        match rule {
            ClosestPoint::Surface => self.closest_on_surface(z),
            ClosestPoint::InverseDistance { k } => (self.inverse_distance_average(z, k), None),
            ClosestPoint::Facing => {
                let nearest = self.nearest_facing(z, facing);
                (nearest.point, nearest.normal)
            }
        }
    }

    /// The normals of [`Self::surface_points`], in their order.
    pub(crate) fn surface_normals(&self) -> impl Iterator<Item = &[f64; 3]> {
        self.surface
            .iter()
            .map(|&v| &self.point_normals[v as usize])
    }

    /// The normal of the model vertex nearest to `z`: which way the model faces there.
    pub(crate) fn normal_near(&self, z: [f64; 3]) -> [f64; 3] {
        let v = self.point_tree.nearest_one::<SquaredEuclidean>(&z).item as usize;
        self.point_normals[v]
    }

    /// The closest point to `z` on the triangles whose normal is less than 90° from `facing`;
    /// [`Self::nearest_on_surface`]'s where none is (or `facing` is zero).
    pub(crate) fn nearest_facing(&self, z: [f64; 3], facing: [f64; 3]) -> Nearest {
        if facing == [0.0; 3] {
            return self.nearest_on_surface(z);
        }
        let accept = |t: usize| vec3::dot(self.normals[t], facing) > 0.0;
        // Every triangle holding a point within d of z has its centre within d + its radius;
        // a search out to `reach` is therefore exact once the best accepted point lies within
        // `reach - small_radius`, and else is widened.
        let to_vertex = self
            .point_tree
            .nearest_one::<SquaredEuclidean>(&z)
            .distance
            .sqrt();
        // Every centre lies in the bounding box, so within `to_vertex + extent` of z: a search
        // that far has seen every triangle.
        let everything = to_vertex + self.extent + self.small_radius;
        let mut reach = to_vertex + self.small_radius;
        loop {
            let mut best: Option<(f64, Nearest)> = None;
            for (t, _) in self.triangles_near(z, reach).filter(|&(t, _)| accept(t)) {
                let [a, b, c] = self.triangles[t].map(|v| self.points[v as usize]);
                let (q, inside, weights) = closest_in_triangle(z, a, b, c);
                let d2 = vec3::dot(vec3::sub(q, z), vec3::sub(q, z));
                if best.as_ref().is_none_or(|(b2, _)| d2 < *b2) {
                    let normal = self.normals[t];
                    best = Some((
                        d2,
                        Nearest {
                            point: q,
                            normal: (inside && normal != [0.0; 3]).then_some(normal),
                            corners: self.triangles[t],
                            weights,
                        },
                    ));
                }
            }
            match best {
                Some((d2, nearest)) if d2.sqrt() + self.small_radius <= reach => return nearest,
                _ if reach >= everything => {
                    return best.map_or_else(|| self.nearest_on_surface(z), |b| b.1);
                }
                _ => reach = (2.0 * reach).min(everything),
            }
        }
    }

    /// The small triangles whose centre lies within `reach` of `z`, each with that distance,
    /// and every large one (with 0): all that may hold a point within `reach − small_radius`.
    fn triangles_near(&self, z: [f64; 3], reach: f64) -> impl Iterator<Item = (usize, f64)> + '_ {
        let candidates = self
            .small_tree
            .within_unsorted::<SquaredEuclidean>(&z, reach * reach);
        candidates
            .into_iter()
            .flat_map(move |c| {
                let to_centre = c.distance.sqrt();
                self.small_groups[c.item as usize]
                    .iter()
                    .map(move |&t| (t as usize, to_centre))
            })
            .chain(self.large.iter().map(|&t| (t as usize, 0.0)))
    }

    fn closest_on_surface(&self, z: [f64; 3]) -> ([f64; 3], Option<[f64; 3]>) {
        let nearest = self.nearest_on_surface(z);
        (nearest.point, nearest.normal)
    }

    /// The exact closest point to `z` on the triangles, with where it lies on them.
    pub(crate) fn nearest_on_surface(&self, z: [f64; 3]) -> Nearest {
        // A surface point (the nearest vertex) bounds the distance; every triangle that could
        // hold a nearer point has its centre within that bound plus its own radius.
        let nearest = self.point_tree.nearest_one::<SquaredEuclidean>(&z);
        let v = nearest.item as u32;
        let mut best = Nearest {
            point: self.points[v as usize],
            normal: None,
            corners: [v; 3],
            weights: [1.0, 0.0, 0.0],
        };
        let mut best_d2 = nearest.distance;
        let reach = best_d2.sqrt() + self.small_radius;
        for (t, to_centre) in self.triangles_near(z, reach) {
            // A triangle lies within its radius of its centre, so none of it is nearer than
            // `to_centre - radius`; one that far beyond the best (with a margin far above the
            // rounding of either distance) cannot win, and skipping it changes no result.
            let beyond = to_centre - self.radii[t];
            if beyond > 0.0 && beyond * beyond > best_d2 * (1.0 + 1e-9) {
                continue;
            }
            let [a, b, c] = self.triangles[t].map(|v| self.points[v as usize]);
            let (q, inside, weights) = closest_in_triangle(z, a, b, c);
            let d2 = vec3::dot(vec3::sub(q, z), vec3::sub(q, z));
            if d2 < best_d2 {
                best_d2 = d2;
                let normal = vec3::cross(vec3::sub(b, a), vec3::sub(c, a));
                let length = vec3::norm(normal);
                best = Nearest {
                    point: q,
                    normal: (inside && length > 0.0).then(|| vec3::scale(normal, 1.0 / length)),
                    corners: self.triangles[t],
                    weights,
                };
            }
        }
        best
    }

    fn inverse_distance_average(&self, z: [f64; 3], k: usize) -> [f64; 3] {
        let nearest = self.point_tree.nearest_n::<SquaredEuclidean>(&z, k.max(1));
        let mut sum = [0.0; 3];
        let mut weights = 0.0;
        for found in &nearest {
            let p = self.points[found.item as usize];
            let d = found.distance.sqrt();
            if d == 0.0 {
                return p;
            }
            sum = vec3::add(sum, vec3::scale(p, 1.0 / d));
            weights += 1.0 / d;
        }
        vec3::scale(sum, 1.0 / weights)
    }
}

/// A triangle's normal, twice its area long (by its corners' order).
fn triangle_normal([a, b, c]: [[f64; 3]; 3]) -> [f64; 3] {
    vec3::cross(vec3::sub(b, a), vec3::sub(c, a))
}

/// Area-weighted unit normals at the points of a mesh (zero at a point on no triangle).
pub(crate) fn vertex_normals(points: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<[f64; 3]> {
    let mut normals = vec![[0.0; 3]; points.len()];
    for t in triangles {
        let n = triangle_normal(t.map(|v| points[v as usize]));
        for &v in t {
            normals[v as usize] = vec3::add(normals[v as usize], n);
        }
    }
    normals.iter_mut().for_each(|n| *n = unit(*n));
    normals
}

/// `v` scaled to unit length; zero stays zero.
fn unit(v: [f64; 3]) -> [f64; 3] {
    let length = vec3::norm(v);
    if length > 0.0 {
        vec3::scale(v, 1.0 / length)
    } else {
        v
    }
}

/// The point of triangle `abc` closest to `p` (by the triangle's Voronoi regions: vertices,
/// edges, interior).
pub fn closest_on_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    closest_in_triangle(p, a, b, c).0
}

/// The closest point, whether it is inside the triangle (not on an edge or corner), and its
/// barycentric weights on `a`, `b`, `c` (the point itself is computed as before the weights
/// were added, to the bit).
fn closest_in_triangle(
    p: [f64; 3],
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
) -> ([f64; 3], bool, [f64; 3]) {
    use vec3::{add, dot, scale, sub};
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, false, [1.0, 0.0, 0.0]);
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, false, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return (add(a, scale(ab, t)), false, [1.0 - t, t, 0.0]);
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, false, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return (add(a, scale(ac, t)), false, [1.0 - t, 0.0, t]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (add(b, scale(sub(c, b), t)), false, [0.0, 1.0 - t, t]);
    }
    let denominator = va + vb + vc;
    if denominator <= 0.0 {
        // A degenerate triangle: the nearest of its corners.
        let corner = (0..3)
            .min_by(|&x, &y| {
                vec3::distance([a, b, c][x], p).total_cmp(&vec3::distance([a, b, c][y], p))
            })
            .expect("three corners");
        let mut weights = [0.0; 3];
        weights[corner] = 1.0;
        return ([a, b, c][corner], false, weights);
    }
    let v = vb / denominator;
    let w = vc / denominator;
    (
        add(a, add(scale(ab, v), scale(ac, w))),
        true,
        [1.0 - v - w, v, w],
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use mesh::SplitMix64;

    /// A `kx` × `ky` grid of unit spacing at height `height(x, y)`, two triangles a square:
    /// its points (row by row) and triangles.
    pub(crate) fn grid_surface(
        kx: usize,
        ky: usize,
        mut height: impl FnMut(usize, usize) -> f64,
    ) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut points = Vec::new();
        for y in 0..ky {
            for x in 0..kx {
                points.push([x as f64, y as f64, height(x, y)]);
            }
        }
        let id = |x: usize, y: usize| (y * kx + x) as u32;
        let mut triangles = Vec::new();
        for y in 0..ky - 1 {
            for x in 0..kx - 1 {
                triangles.push([id(x, y), id(x + 1, y), id(x + 1, y + 1)]);
                triangles.push([id(x, y), id(x + 1, y + 1), id(x, y + 1)]);
            }
        }
        (points, triangles)
    }

    /// Slow oracle: the closest point over a dense grid of barycentric points.
    fn sampled_closest(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
        let k = 200;
        let mut best = f64::INFINITY;
        for i in 0..=k {
            for j in 0..=k - i {
                let (u, v) = (i as f64 / k as f64, j as f64 / k as f64);
                let q = vec3::add(
                    a,
                    vec3::add(
                        vec3::scale(vec3::sub(b, a), u),
                        vec3::scale(vec3::sub(c, a), v),
                    ),
                );
                best = best.min(vec3::distance(p, q));
            }
        }
        best
    }

    #[test]
    fn closest_on_triangle_matches_a_dense_scan() {
        let mut rng = SplitMix64::new(7);
        let mut point = || {
            [
                rng.next_f64() * 2.0 - 1.0,
                rng.next_f64() * 2.0 - 1.0,
                rng.next_f64() * 2.0 - 1.0,
            ]
        };
        for _ in 0..200 {
            let (a, b, c, p) = (point(), point(), point(), point());
            let exact = vec3::distance(p, closest_on_triangle(p, a, b, c));
            let scanned = sampled_closest(p, a, b, c);
            assert!(exact <= scanned + 1e-12, "{exact} > {scanned}");
            assert!(scanned - exact < 0.02, "{exact} vs {scanned}");
        }
    }

    #[test]
    fn surface_queries_match_a_linear_scan() {
        // A bumpy 12 × 12 height field with one long triangle across it (a weld's bridge).
        let mut rng = SplitMix64::new(3);
        let k = 12;
        let (points, mut triangles) = grid_surface(k, k, |_, _| 0.3 * rng.next_f64());
        let id = |x: usize, y: usize| (y * k + x) as u32;
        triangles.push([id(0, 0), id(k - 1, 0), id(0, k - 1)]);
        let model = Model::new(points.clone(), triangles.clone()).expect("sound");
        assert_eq!(model.large.len(), 1);
        for _ in 0..300 {
            let z = [
                rng.next_f64() * 14.0 - 1.0,
                rng.next_f64() * 14.0 - 1.0,
                rng.next_f64() * 4.0 - 2.0,
            ];
            let fast = vec3::distance(z, model.closest(z, ClosestPoint::Surface));
            let slow = distance_by_scan(z, &points, &triangles);
            assert!((fast - slow).abs() < 1e-12, "{fast} vs {slow}");
        }
        // The paper's rule lands on a sample when z sits on it.
        let on = model.closest(points[30], ClosestPoint::InverseDistance { k: 4 });
        assert_eq!(on, points[30]);
    }

    #[test]
    fn facing_queries_match_a_scan_of_the_facing_triangles() {
        // An icosphere's triangles face outwards, so a direction accepts the hemisphere that
        // faces that way: random points and directions against a scan of those triangles.
        let sphere = mesh::primitives::icosphere(2, 1.0);
        let points = sphere.positions().to_vec();
        let triangles = sphere.triangles().to_vec();
        let model = Model::new(points.clone(), triangles.clone()).expect("sound");
        let mut rng = SplitMix64::new(11);
        for _ in 0..200 {
            let z: [f64; 3] = std::array::from_fn(|_| 3.0 * rng.next_f64() - 1.5);
            let facing: [f64; 3] = std::array::from_fn(|_| rng.next_f64() - 0.5);
            let fast = vec3::distance(z, model.nearest_facing(z, facing).point);
            let accepted: Vec<[u32; 3]> = triangles
                .iter()
                .zip(&model.normals)
                .filter(|(_, n)| vec3::dot(**n, facing) > 0.0)
                .map(|(t, _)| *t)
                .collect();
            let slow = distance_by_scan(z, &points, &accepted);
            assert!((fast - slow).abs() < 1e-12, "{fast} vs {slow}");
        }
        // Just above the north pole, facing down (as a probe folded over there would), the
        // nearest triangles facing that way are on the lower hemisphere, whose nearest points
        // are on the equator: √(1 + 1.1²) away, not 0.1.
        let above = [0.0, 0.0, 1.1];
        let down = model.nearest_facing(above, [0.0, 0.0, -1.0]).point;
        let equator = (1.0f64 + 1.1 * 1.1).sqrt();
        assert!(
            (vec3::distance(above, down) - equator).abs() < 0.05,
            "{down:?}"
        );
        let up = model.nearest_facing(above, [0.0, 0.0, 1.0]).point;
        assert!(vec3::distance(above, up) < 0.11, "{up:?}");
    }

    /// The distance from `z` to the nearest of `triangles`, one by one: the slow oracle.
    fn distance_by_scan(z: [f64; 3], points: &[[f64; 3]], triangles: &[[u32; 3]]) -> f64 {
        triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| points[v as usize]);
                vec3::distance(z, closest_on_triangle(z, a, b, c))
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// 40 points at one place, and 40 triangles on them with one centre: more than a k-d tree
    /// bucket holds at one position. The model is built and answers as a linear scan does.
    #[test]
    fn forty_coincident_points_and_centres_are_one_position() {
        let mut points = vec![[0.5, 0.5, 0.0]; 40];
        points.extend([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 2.0, 1.0]]);
        let mut triangles: Vec<[u32; 3]> = (0..40).map(|k| [k, 40, 41]).collect();
        triangles.push([40, 41, 42]);
        let model = Model::new(points.clone(), triangles.clone()).unwrap();
        let mut rng = SplitMix64::new(9);
        for _ in 0..100 {
            let z = [
                rng.next_f64() * 3.0 - 0.5,
                rng.next_f64() * 3.0 - 0.5,
                rng.next_f64() * 2.0 - 0.5,
            ];
            let fast = vec3::distance(z, model.closest(z, ClosestPoint::Surface));
            let slow = distance_by_scan(z, &points, &triangles);
            assert!((fast - slow).abs() < 1e-12, "{fast} vs {slow}");
            let averaged = model.closest(z, ClosestPoint::InverseDistance { k: 3 });
            assert!(averaged.iter().all(|c| c.is_finite()));
        }
    }

    #[test]
    fn bad_models_are_refused() {
        assert!(Model::new(vec![[0.0; 3]], vec![]).is_err());
        let err = Model::new(vec![[0.0; 3]; 3], vec![[0, 1, 5]]).unwrap_err();
        assert!(err.to_string().contains("point 5"), "{err}");
    }
}
