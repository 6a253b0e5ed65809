//! The cost σ of eq. 19 and its gradient (eqs. 24–29), with the shortest paths 𝓘 and the
//! closest points Y* either fixed (the inner problem of eq. 30) or recomputed at Z (the true
//! cost).

use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

use argmin::core::{CostFunction, Error, Gradient};
use mesh::vec3;

use crate::model::{ClosestPoint, Model};
use crate::path_tensor::PathForest;
use crate::probe::{Probe, edge_lengths};

/// Which intrinsic term d_int measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum IntrinsicTerm {
    /// All pairs: `(1/N²) ‖D̂(Z) − D_X̂‖²_F` with D̂ by Dijkstra on the probe's edges (eq. 24;
    /// default).
    Global,
    /// Neighbours only: `(1/|E|) Σ_E (d_X̂ − ‖z_k − z_l‖)²` (eq. 20). It is blind to deformations
    /// that keep edges but fold the shape, which is why the paper uses the global term.
    Local,
}

impl IntrinsicTerm {
    /// The config name: `"global"` or `"local"`.
    pub fn name(&self) -> &'static str {
        match self {
            IntrinsicTerm::Global => "global",
            IntrinsicTerm::Local => "local",
        }
    }
}

/// How the inner problem of eq. 30 models d²(z_i, Ŷ) around the current closest point y*_i.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Misfit {
    /// `‖z_i − y*_i‖²` with y* fixed (eq. 29, the paper's, as in point-to-point ICP): exact at
    /// the current Z but blind to sliding along the surface, so the outer iteration converges
    /// slowly, as point-to-point ICP does.
    Point,
    /// `((z_i − y*_i)·n_i)²` with n_i the normal of the triangle y*_i lies inside (point-to-plane,
    /// as in Chen and Medioni's ICP; default): the same value and gradient at the current Z
    /// wherever y*_i is inside a triangle, and a model of the surface that lets points slide
    /// along it; `Point` where y*_i is on an edge or corner, and with the inverse-distance rule.
    Plane,
}

impl Misfit {
    /// The config name: `"point"` or `"plane"`.
    pub fn name(&self) -> &'static str {
        match self {
            Misfit::Point => "point",
            Misfit::Plane => "plane",
        }
    }
}

/// Both terms at one Z (mesh units squared).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terms {
    /// d_int.
    pub intrinsic: f64,
    /// d_ext.
    pub extrinsic: f64,
}

impl Terms {
    /// `d_int + λ d_ext`.
    pub fn cost(&self, lambda: f64) -> f64 {
        self.intrinsic + lambda * self.extrinsic
    }
}

/// The state that eq. 30 holds fixed around a Z: the shortest-path trees and the closest points.
pub(crate) struct Linearisation {
    pub forest: PathForest,
    pub targets: Vec<[f64; 3]>,
    /// The tangent plane's normal at each target, where the misfit is point-to-plane.
    pub normals: Vec<Option<[f64; 3]>>,
    /// The true terms at that Z.
    pub terms: Terms,
    /// Time spent on the shortest paths and on the closest points.
    pub paths_time: Duration,
    pub closest_time: Duration,
}

/// Shortest paths and closest points at `z`, and the true cost there.
pub(crate) fn linearise(
    probe: &Probe,
    model: &Model,
    rule: ClosestPoint,
    intrinsic: IntrinsicTerm,
    misfit: Misfit,
    z: &[[f64; 3]],
) -> Linearisation {
    let started = Instant::now();
    let lengths = edge_lengths(z, probe.edges());
    let (forest, distances) = PathForest::shortest(&probe.graph, &lengths);
    let paths_time = started.elapsed();
    let started = Instant::now();
    let (targets, mut normals): (Vec<[f64; 3]>, Vec<Option<[f64; 3]>>) =
        z.iter().map(|&p| model.target(p, rule)).unzip();
    if misfit == Misfit::Point {
        normals.iter_mut().for_each(|n| *n = None);
    }
    let closest_time = started.elapsed();
    let intrinsic = match intrinsic {
        IntrinsicTerm::Global => mean_squared_residual(&distances, &probe.reference),
        IntrinsicTerm::Local => mean_squared_residual(&lengths, &probe.reference_edges),
    };
    let terms = Terms {
        intrinsic,
        extrinsic: extrinsic(z, &targets),
    };
    Linearisation {
        forest,
        targets,
        normals,
        terms,
        paths_time,
        closest_time,
    }
}

fn mean_squared_residual(values: &[f64], reference: &[f64]) -> f64 {
    let sum: f64 = values
        .iter()
        .zip(reference)
        .map(|(d, r)| (d - r) * (d - r))
        .sum();
    sum / values.len() as f64
}

fn extrinsic(z: &[[f64; 3]], targets: &[[f64; 3]]) -> f64 {
    let sum: f64 = z
        .iter()
        .zip(targets)
        .map(|(&p, &y)| {
            let d = vec3::sub(p, y);
            vec3::dot(d, d)
        })
        .sum();
    sum / z.len() as f64
}

/// Edges shorter than this share of the probe's diameter contribute no gradient: 1/d_kl of eq.
/// 27 is unbounded there, and 0 is in the subdifferential of ‖z_k − z_l‖ at z_k = z_l.
const SHORT_EDGE: f64 = 1e-12;

/// σ of eq. 30: the terms with 𝓘 and Y* fixed, as a function of the flattened Z (3N values),
/// for argmin. Cost and gradient are computed together and the last pair is kept, since line
/// searches ask for both at one point; the lowest cost seen is kept too, so a solver that
/// stops with an error still leaves its best point.
pub(crate) struct InnerProblem<'a> {
    pub probe: &'a Probe,
    pub fixed: &'a Linearisation,
    pub lambda: f64,
    pub intrinsic: IntrinsicTerm,
    last: RefCell<Option<Evaluated>>,
    pub best: RefCell<(f64, Vec<f64>)>,
    /// Evaluations of σ and its gradient.
    pub evaluations: Cell<usize>,
    scratch: RefCell<Scratch>,
}

/// A point, σ there and the gradient.
type Evaluated = (Vec<f64>, f64, Vec<f64>);

#[derive(Default)]
struct Scratch {
    lengths: Vec<f64>,
    edge_gradient: Vec<f64>,
    rows: [Vec<f64>; 2],
}

impl<'a> InnerProblem<'a> {
    pub(crate) fn new(
        probe: &'a Probe,
        fixed: &'a Linearisation,
        lambda: f64,
        intrinsic: IntrinsicTerm,
    ) -> Self {
        Self {
            probe,
            fixed,
            lambda,
            intrinsic,
            last: RefCell::new(None),
            best: RefCell::new((f64::INFINITY, Vec::new())),
            evaluations: Cell::new(0),
            scratch: RefCell::new(Scratch::default()),
        }
    }

    /// σ and its gradient at the flattened `z`.
    pub(crate) fn evaluate(&self, z: &[f64]) -> (f64, Vec<f64>) {
        if let Some((at, cost, gradient)) = &*self.last.borrow()
            && at.as_slice() == z
        {
            return (*cost, gradient.clone());
        }
        let (cost, gradient) = self.compute(z);
        self.evaluations.set(self.evaluations.get() + 1);
        let mut best = self.best.borrow_mut();
        if cost < best.0 {
            *best = (cost, z.to_vec());
        }
        *self.last.borrow_mut() = Some((z.to_vec(), cost, gradient.clone()));
        (cost, gradient)
    }

    fn compute(&self, z: &[f64]) -> (f64, Vec<f64>) {
        let probe = self.probe;
        let n = probe.n_points();
        let edges = probe.edges();
        let point = |i: usize| [z[3 * i], z[3 * i + 1], z[3 * i + 2]];
        let mut guard = self.scratch.borrow_mut();
        let s = &mut *guard;
        s.lengths.clear();
        s.lengths.extend(
            edges
                .iter()
                .map(|e| vec3::distance(point(e[0] as usize), point(e[1] as usize))),
        );
        s.edge_gradient.clear();
        s.edge_gradient.resize(edges.len(), 0.0);
        let intrinsic = match self.intrinsic {
            IntrinsicTerm::Global => {
                let scale = 2.0 / (n * n) as f64;
                let sum = self.fixed.forest.residuals(
                    &s.lengths,
                    &probe.reference,
                    scale,
                    &mut s.rows,
                    &mut s.edge_gradient,
                );
                sum / (n * n) as f64
            }
            IntrinsicTerm::Local => {
                let scale = 2.0 / edges.len() as f64;
                let mut sum = 0.0;
                for (k, (l, r)) in s.lengths.iter().zip(&probe.reference_edges).enumerate() {
                    let residual = l - r;
                    sum += residual * residual;
                    s.edge_gradient[k] = scale * residual;
                }
                sum / edges.len() as f64
            }
        };
        let mut gradient = vec![0.0; 3 * n];
        let short = SHORT_EDGE * probe.diameter();
        for (k, e) in edges.iter().enumerate() {
            let length = s.lengths[k];
            if length <= short {
                continue;
            }
            let (a, b) = (e[0] as usize, e[1] as usize);
            let factor = s.edge_gradient[k] / length;
            for m in 0..3 {
                let g = factor * (z[3 * a + m] - z[3 * b + m]);
                gradient[3 * a + m] += g;
                gradient[3 * b + m] -= g;
            }
        }
        let mut extrinsic = 0.0;
        let scale = 2.0 * self.lambda / n as f64;
        for (i, (y, normal)) in self
            .fixed
            .targets
            .iter()
            .zip(&self.fixed.normals)
            .enumerate()
        {
            let d: [f64; 3] = std::array::from_fn(|m| z[3 * i + m] - y[m]);
            match normal {
                Some(n) => {
                    let along = vec3::dot(d, *n);
                    extrinsic += along * along;
                    for m in 0..3 {
                        gradient[3 * i + m] += scale * along * n[m];
                    }
                }
                None => {
                    extrinsic += vec3::dot(d, d);
                    for m in 0..3 {
                        gradient[3 * i + m] += scale * d[m];
                    }
                }
            }
        }
        (intrinsic + self.lambda * extrinsic / n as f64, gradient)
    }
}

impl CostFunction for InnerProblem<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.evaluate(z).0)
    }
}

impl Gradient for InnerProblem<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, z: &Vec<f64>) -> Result<Vec<f64>, Error> {
        Ok(self.evaluate(z).1)
    }
}

/// Z as 3N values.
pub(crate) fn flatten(z: &[[f64; 3]]) -> Vec<f64> {
    z.iter().flatten().copied().collect()
}

/// 3N values as Z.
pub(crate) fn unflatten(z: &[f64]) -> Vec<[f64; 3]> {
    z.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::probe::tests::grid;
    use mesh::SplitMix64;

    fn flat_model() -> Model {
        let points = vec![
            [-10.0, -10.0, 1.0],
            [10.0, -10.0, 1.0],
            [10.0, 10.0, 1.0],
            [-10.0, 10.0, 1.0],
        ];
        Model::new(points, vec![[0, 1, 2], [0, 2, 3]]).expect("sound")
    }

    /// The gradient of eqs. 25–29 against central differences of σ, with 𝓘 and Y* fixed at a
    /// randomly deformed grid.
    #[test]
    fn gradient_agrees_with_finite_differences() {
        let probe = grid(5);
        let model = flat_model();
        let mut rng = SplitMix64::new(11);
        let z: Vec<[f64; 3]> = probe
            .positions()
            .iter()
            .map(|p| {
                [
                    p[0] + 0.3 * rng.next_f64(),
                    p[1] + 0.3 * rng.next_f64(),
                    0.5 * rng.next_f64(),
                ]
            })
            .collect();
        for term in [IntrinsicTerm::Global, IntrinsicTerm::Local] {
            for (rule, misfit) in [
                (ClosestPoint::Surface, Misfit::Point),
                (ClosestPoint::Surface, Misfit::Plane),
                (ClosestPoint::InverseDistance { k: 3 }, Misfit::Point),
            ] {
                let fixed = linearise(&probe, &model, rule, term, misfit, &z);
                let problem = InnerProblem::new(&probe, &fixed, 0.7, term);
                let flat = flatten(&z);
                let (cost, gradient) = problem.evaluate(&flat);
                // At the linearisation point the fixed cost is the true one.
                assert!((cost - fixed.terms.cost(0.7)).abs() < 1e-12 * cost.max(1.0));
                let h = 1e-6;
                for k in 0..flat.len() {
                    let mut plus = flat.clone();
                    plus[k] += h;
                    let mut minus = flat.clone();
                    minus[k] -= h;
                    let numeric =
                        (problem.evaluate(&plus).0 - problem.evaluate(&minus).0) / (2.0 * h);
                    assert!(
                        (numeric - gradient[k]).abs() < 1e-6 * (1.0 + gradient[k].abs()),
                        "{term:?} {rule:?} {misfit:?} coordinate {k}: {numeric} vs {}",
                        gradient[k]
                    );
                }
            }
        }
    }

    #[test]
    fn the_undeformed_probe_has_no_intrinsic_cost() {
        let probe = grid(4);
        let fixed = linearise(
            &probe,
            &flat_model(),
            ClosestPoint::Surface,
            IntrinsicTerm::Global,
            Misfit::Plane,
            probe.positions(),
        );
        assert_eq!(fixed.terms.intrinsic, 0.0);
        // Every point is 1 below the model's plane.
        assert!((fixed.terms.extrinsic - 1.0).abs() < 1e-12);
    }
}
