//! Scalar distances from a Pareto frontier (section 3.2 and eqs. 16–17). Each works on the
//! non-dominated points, normalised by the probe's squared diameter, joined by straight lines:
//! the frontier as a curve from (0-ish, d_ext of the stiffest fit) to (d_int of the closest
//! fit, 0-ish).

use crate::frontier::{Frontier, non_dominated};

/// How a frontier becomes one number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scalarization {
    /// `min (d_int + λ d_ext)` over the frontier (eqs. 16–17 with the λ-norm; the paper's
    /// joint distance).
    LambdaNorm(f64),
    /// The area under the frontier, with d_ext held at its first value from d_int = 0.
    Area,
    /// The value where d_int = d_ext (the least `max(d_int, d_ext)` on the curve; in the spirit
    /// of the equal error rate).
    Equal,
    /// d_ext where d_int = ε (the probe may stretch by ε; d_ext of the stiffest fit below the
    /// first point, and of the last fit beyond the last).
    FixedIntrinsic(f64),
    /// The Euclidean distance from the utopia point (0, 0) to the curve.
    Utopia,
}

impl Scalarization {
    /// The config name: `"lambda-norm"`, `"area"`, `"equal"`, `"fixed-intrinsic"` or
    /// `"utopia"`.
    pub fn name(&self) -> &'static str {
        match self {
            Scalarization::LambdaNorm(_) => "lambda-norm",
            Scalarization::Area => "area",
            Scalarization::Equal => "equal",
            Scalarization::FixedIntrinsic(_) => "fixed-intrinsic",
            Scalarization::Utopia => "utopia",
        }
    }

    /// The scalar distance of `frontier` (dimensionless).
    pub fn value(&self, frontier: &Frontier) -> f64 {
        self.of_points(&frontier.normalized())
    }

    /// The scalar distance of a frontier given as its normalised `(d_int, d_ext)` points (at
    /// least one; dominated points are ignored).
    ///
    /// # Panics
    /// If `points` is empty.
    pub fn of_points(&self, points: &[(f64, f64)]) -> f64 {
        assert!(!points.is_empty(), "a frontier has points");
        let curve = non_dominated(points);
        let segments = || curve.windows(2).map(|w| (w[0], w[1]));
        match *self {
            Scalarization::LambdaNorm(lambda) => curve
                .iter()
                .map(|p| p.0 + lambda * p.1)
                .fold(f64::INFINITY, f64::min),
            Scalarization::Area => {
                curve[0].0 * curve[0].1
                    + segments()
                        .map(|(a, b)| 0.5 * (a.1 + b.1) * (b.0 - a.0))
                        .sum::<f64>()
            }
            Scalarization::Equal => {
                let mut best = curve
                    .iter()
                    .map(|p| p.0.max(p.1))
                    .fold(f64::INFINITY, f64::min);
                for (a, b) in segments() {
                    // d_int − d_ext changes sign along the segment: they meet inside it.
                    let (fa, fb) = (a.0 - a.1, b.0 - b.1);
                    if fa < 0.0 && fb > 0.0 {
                        let t = fa / (fa - fb);
                        best = best.min(a.0 + t * (b.0 - a.0));
                    }
                }
                best
            }
            Scalarization::FixedIntrinsic(epsilon) => {
                if epsilon <= curve[0].0 {
                    return curve[0].1;
                }
                for (a, b) in segments() {
                    if epsilon <= b.0 {
                        let t = (epsilon - a.0) / (b.0 - a.0);
                        return a.1 + t * (b.1 - a.1);
                    }
                }
                curve[curve.len() - 1].1
            }
            Scalarization::Utopia => {
                let mut best = curve
                    .iter()
                    .map(|p| p.0.hypot(p.1))
                    .fold(f64::INFINITY, f64::min);
                for (a, b) in segments() {
                    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                    let t = -(a.0 * dx + a.1 * dy) / (dx * dx + dy * dy);
                    if t > 0.0 && t < 1.0 {
                        best = best.min((a.0 + t * dx).hypot(a.1 + t * dy));
                    }
                }
                best
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::Terms;
    use crate::frontier::FrontierPoint;

    fn frontier(points: &[(f64, f64)]) -> Frontier {
        Frontier {
            points: points
                .iter()
                .map(|&(intrinsic, extrinsic)| FrontierPoint {
                    lambda: 1.0,
                    terms: Terms {
                        intrinsic: 4.0 * intrinsic,
                        extrinsic: 4.0 * extrinsic,
                    },
                    start: 0,
                    outer_iterations: 1,
                    converged: true,
                    z: Vec::new(),
                })
                .collect(),
            scale: 4.0,
            profile: Default::default(),
            fits: points.len(),
            outer_iterations: points.len(),
        }
    }

    #[test]
    fn scalarizations_of_a_straight_frontier() {
        // The segment from (0, 2) to (2, 0), with a dominated point that must not count.
        let f = frontier(&[(0.0, 2.0), (1.0, 1.0), (2.0, 0.0), (2.0, 1.5)]);
        assert_eq!(Scalarization::LambdaNorm(0.5).value(&f), 1.0);
        assert_eq!(Scalarization::Area.value(&f), 2.0);
        assert_eq!(Scalarization::Equal.value(&f), 1.0);
        assert_eq!(Scalarization::FixedIntrinsic(0.5).value(&f), 1.5);
        assert_eq!(Scalarization::FixedIntrinsic(5.0).value(&f), 0.0);
        assert!((Scalarization::Utopia.value(&f) - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn the_equal_point_is_found_inside_a_segment() {
        let f = frontier(&[(0.0, 3.0), (3.0, 0.0)]);
        assert!((Scalarization::Equal.value(&f) - 1.5).abs() < 1e-15);
        let utopia = Scalarization::Utopia.value(&f);
        assert!((utopia - 1.5 * 2f64.sqrt()).abs() < 1e-12);
        // Held flat left of the first point: a rectangle plus a triangle.
        let g = frontier(&[(1.0, 2.0), (2.0, 0.0)]);
        assert_eq!(Scalarization::Area.value(&g), 3.0);
    }
}
