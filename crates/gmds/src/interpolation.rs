//! Geodesic distances between points inside triangles, interpolated from the distances between
//! the model's samples.
//!
//! **Three-point** (the default; Bronstein, Bronstein and Kimmel, SIAM J. Sci. Comput. 28(5),
//! 2006): the distances from a source to a triangle's three corners are taken as those of a
//! virtual source in the triangle's unfolded plane, and the distance to an interior point is
//! that source's Euclidean distance. Written with barycentric coordinates `b` and edge lengths
//! `ℓ`, this is `d²(u) = Σ_k b_k d_k² − Q(b)` with `Q(b) = Σ_{k<l} b_k b_l ℓ_kl²`: the unique
//! quadratic of Hessian 2I in the plane through the three squared distances. For two interior
//! points the rule applied twice gives `d²(u, u') = bᵀ D²[t, t'] b' − Q(b) − Q(b')`, symmetric,
//! zero from a point to itself, and exact on a flat mesh. Edge lengths are the geodesic
//! distances between the corners, so the model is intrinsic throughout.
//!
//! **Bilinear** (an option, the cheaper rule of some GMDS codes): `d(u, u') = bᵀ D[t, t'] b'`.
//! It is not zero from a point to itself (about half an edge at a centroid) and makes short
//! distances too long: an error floor that no optimisation can remove.
//!
//! Both rules are evaluated through a *field*: for a point `u` and every sample `v`, the
//! interpolated value at `v` (`d²(v, u)` for three-point, `d(v, u)` for bilinear). A second
//! point reads the field at its three corners.

use crate::model::{Model, SurfacePoint};

/// The rule for distances between interior points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Interpolation {
    /// Unfolded three-point interpolation of squared distances (exact on flat meshes).
    #[default]
    ThreePoint,
    /// Bilinear interpolation of distances.
    Bilinear,
}

impl Interpolation {
    /// The rule's name in configs: `"three-point"` or `"bilinear"`.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::ThreePoint => "three-point",
            Interpolation::Bilinear => "bilinear",
        }
    }

    /// The rule of a name, as [`Interpolation::name`] gives it.
    pub fn from_name(name: &str) -> Option<Self> {
        [Interpolation::ThreePoint, Interpolation::Bilinear]
            .into_iter()
            .find(|i| i.name() == name)
    }

    /// The field of `point` at sample `v`.
    pub(crate) fn field_at(self, model: &Model, v: usize, point: SurfacePoint) -> f64 {
        let d = model.distances();
        let t = model.corners(point.triangle);
        let b = point.barycentric;
        match self {
            Interpolation::ThreePoint => {
                let mut s = -quadratic(model.edge_sq(point.triangle), b);
                for k in 0..3 {
                    s += b[k] * d[[v, t[k] as usize]].powi(2);
                }
                s
            }
            Interpolation::Bilinear => (0..3).map(|k| b[k] * d[[v, t[k] as usize]]).sum(),
        }
    }

    /// The distance from `point` to a point whose field has values `field` at `point`'s
    /// triangle's corners.
    #[inline]
    pub(crate) fn distance(self, edge_sq: [f64; 3], b: [f64; 3], field: [f64; 3]) -> f64 {
        let s = b[0] * field[0] + b[1] * field[1] + b[2] * field[2];
        match self {
            Interpolation::ThreePoint => (s - quadratic(edge_sq, b)).max(0.0).sqrt(),
            Interpolation::Bilinear => s,
        }
    }

    /// The distance from a field's value at a sample.
    #[inline]
    pub(crate) fn at_vertex(self, field: f64) -> f64 {
        match self {
            Interpolation::ThreePoint => field.max(0.0).sqrt(),
            Interpolation::Bilinear => field,
        }
    }
}

/// `Q(b) = b0 b1 ℓ01² + b1 b2 ℓ12² + b2 b0 ℓ20²`.
#[inline]
pub(crate) fn quadratic(edge_sq: [f64; 3], b: [f64; 3]) -> f64 {
    b[0] * b[1] * edge_sq[0] + b[1] * b[2] * edge_sq[1] + b[2] * b[0] * edge_sq[2]
}

/// `∂Q/∂b_k`.
#[inline]
pub(crate) fn quadratic_gradient(edge_sq: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        b[1] * edge_sq[0] + b[2] * edge_sq[2],
        b[0] * edge_sq[0] + b[2] * edge_sq[1],
        b[1] * edge_sq[1] + b[0] * edge_sq[2],
    ]
}

impl Model {
    /// The interpolated geodesic distance between two surface points (mesh units).
    pub fn distance(&self, a: SurfacePoint, b: SurfacePoint, rule: Interpolation) -> f64 {
        let t = self.corners(a.triangle);
        let field = t.map(|v| rule.field_at(self, v as usize, b));
        rule.distance(self.edge_sq(a.triangle), a.barycentric, field)
    }

    /// The interpolated geodesic distance from sample `v` to a surface point (mesh units).
    pub fn distance_to_sample(&self, v: usize, point: SurfacePoint, rule: Interpolation) -> f64 {
        rule.at_vertex(rule.field_at(self, v, point))
    }
}

impl Model {
    /// The distance from some source to `point`, interpolated from the source's distances to
    /// the corners of `point`'s triangle (mesh units).
    pub fn interpolate(
        &self,
        point: SurfacePoint,
        corner_distances: [f64; 3],
        rule: Interpolation,
    ) -> f64 {
        let field = match rule {
            Interpolation::ThreePoint => corner_distances.map(|d| d * d),
            Interpolation::Bilinear => corner_distances,
        };
        rule.distance(self.edge_sq(point.triangle), point.barycentric, field)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh::SplitMix64;

    use crate::model::tests::flat;

    fn random_point(model: &Model, rng: &mut SplitMix64) -> SurfacePoint {
        let t = rng.below(model.triangles().len()) as u32;
        let (a, b) = (rng.next_f64(), rng.next_f64());
        let (a, b) = if a + b > 1.0 {
            (1.0 - a, 1.0 - b)
        } else {
            (a, b)
        };
        SurfacePoint {
            triangle: t,
            barycentric: [1.0 - a - b, a, b],
        }
    }

    #[test]
    fn three_point_is_exact_on_a_flat_mesh_and_bilinear_is_not() {
        let model = flat(6);
        let mut rng = SplitMix64::new(7);
        let mut bilinear_error = 0.0f64;
        for _ in 0..500 {
            let (a, b) = (
                random_point(&model, &mut rng),
                random_point(&model, &mut rng),
            );
            let exact = mesh::vec3::norm(mesh::vec3::sub(model.position(a), model.position(b)));
            let three = model.distance(a, b, Interpolation::ThreePoint);
            assert!((three - exact).abs() < 1e-9, "{three} vs {exact}");
            assert!((model.distance(b, a, Interpolation::ThreePoint) - three).abs() < 1e-9);
            bilinear_error =
                bilinear_error.max((model.distance(a, b, Interpolation::Bilinear) - exact).abs());
        }
        // Bilinear interpolation's floor: about half an edge (edges here are 1 and √2).
        assert!(bilinear_error > 0.2, "bilinear error {bilinear_error}");
    }

    #[test]
    fn a_point_is_at_distance_zero_from_itself_only_with_three_point() {
        let model = flat(4);
        let centroid = SurfacePoint {
            triangle: 3,
            barycentric: [1.0 / 3.0; 3],
        };
        assert!(model.distance(centroid, centroid, Interpolation::ThreePoint) < 1e-7);
        assert!(model.distance(centroid, centroid, Interpolation::Bilinear) > 0.3);
        // At the samples both rules give the matrix entries.
        let (a, b) = (model.vertex_point(0), model.vertex_point(5));
        for rule in [Interpolation::ThreePoint, Interpolation::Bilinear] {
            let d = model.distance(a, b, rule);
            assert!((d - model.distances()[[0, 5]]).abs() < 1e-12);
        }
    }

    #[test]
    fn rule_names_round_trip() {
        for rule in [Interpolation::ThreePoint, Interpolation::Bilinear] {
            assert_eq!(Interpolation::from_name(rule.name()), Some(rule));
        }
        assert_eq!(Interpolation::from_name("cubic"), None);
    }
}
