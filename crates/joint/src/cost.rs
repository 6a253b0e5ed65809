//! The cost σ of eq. 19 and its gradient (eqs. 24–29), with the shortest paths 𝓘 and the
//! closest points Y* either fixed (the inner problem of eq. 30) or recomputed at Z (the true
//! cost).

use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

use argmin::core::{CostFunction, Error, Gradient};
use mesh::vec3;

use crate::error::JointError;
use crate::fit::JointParams;
use crate::model::{ClosestPoint, Model, Nearest, vertex_normals};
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

/// What d_ext measures: the paper's one-sided sum of eq. 19, or both halves of the Hausdorff
/// distance d_H(Y, Z) that section 3.3 discretises.
///
/// The default is two-sided. A distance between shapes should say how well the probe can
/// become the model; the one-sided half says only how well it can lie on the model. A probe
/// that covers part of the model (a thin probe along one limb, or a large probe folded into a
/// smaller body, whose graph geodesics do not see the fold) fits as well as one that covers
/// all of it, so a directed number measures containment, and a symmetrisation of two such
/// numbers picks the direction that is easier to contain. Section 3.3 defines d_ext as the
/// two-sided d_H; eq. 19 keeps one half of it. The choice was made by this argument and
/// checked on meshings no default was tuned on (`results/README.md`, "The joint distance
/// held out").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum ExtrinsicTerm {
    /// `(1/N) Σ_i d²(z_i, Ŷ)`, from the probe's points to the model's surface (eq. 19, the
    /// paper's). A probe that covers only part of the model (a thin probe along a limb of a
    /// larger body) fits as well as one that covers all of it.
    OneSided,
    /// The mean of that half and the other: `½ [(1/N) Σ_i d²(z_i, Ŷ) + (1/K) Σ_k d²(y_k, Ẑ)]`,
    /// adding the squared distance of each of the model's first K points
    /// (`JointParams::coverage_points`, by default as many as the probe's) to the deformed
    /// probe's triangles, so a fit must also cover the model. The mean of the halves (not
    /// their sum) keeps d_ext the one-sided value where the two halves agree, so a λ weighs
    /// the same.
    TwoSided,
}

impl ExtrinsicTerm {
    /// The config name: `"one-sided"` or `"two-sided"`.
    pub fn name(&self) -> &'static str {
        match self {
            ExtrinsicTerm::OneSided => "one-sided",
            ExtrinsicTerm::TwoSided => "two-sided",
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
    /// The two-sided term's other half: for each model point, where it is nearest to the
    /// deformed probe's triangles (corners are probe points) and, for the point-to-plane
    /// misfit, that triangle's normal. Empty for the one-sided term.
    pub coverage: Vec<Nearest>,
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
    params: &JointParams,
    z: &[[f64; 3]],
) -> Result<Linearisation, JointError> {
    let started = Instant::now();
    let lengths = edge_lengths(z, probe.edges());
    let (forest, distances) = PathForest::shortest(&probe.graph, &lengths);
    let paths_time = started.elapsed();
    let started = Instant::now();
    let facing = params.closest == ClosestPoint::Facing;
    let probe_normals = if facing {
        vertex_normals(z, probe.triangles())
    } else {
        vec![[0.0; 3]; z.len()]
    };
    let sign = if facing {
        orientation(model, z, &probe_normals)
    } else {
        0.0
    };
    let (targets, mut normals): (Vec<[f64; 3]>, Vec<Option<[f64; 3]>>) = z
        .iter()
        .zip(&probe_normals)
        .map(|(&p, &n)| model.target(p, params.closest, vec3::scale(n, sign)))
        .unzip();
    let mut coverage = match params.extrinsic {
        ExtrinsicTerm::OneSided => Vec::new(),
        ExtrinsicTerm::TwoSided => {
            if probe.triangles().is_empty() {
                return Err(JointError::Empty(NO_PROBE_TRIANGLES));
            }
            let deformed = Model::new(z.to_vec(), probe.triangles().to_vec())?;
            model
                .surface_points()
                .zip(model.surface_normals())
                .take(params.coverage_points.unwrap_or(z.len()))
                .map(|(&y, &n)| match facing {
                    true => deformed.nearest_facing(y, vec3::scale(n, sign)),
                    false => deformed.nearest_on_surface(y),
                })
                .collect()
        }
    };
    if params.misfit == Misfit::Point {
        normals.iter_mut().for_each(|n| *n = None);
        coverage.iter_mut().for_each(|c| c.normal = None);
    }
    let closest_time = started.elapsed();
    let intrinsic = match params.intrinsic {
        IntrinsicTerm::Global => mean_squared_residual(&distances, &probe.reference),
        IntrinsicTerm::Local => mean_squared_residual(&lengths, &probe.reference_edges),
    };
    let one_sided = mean_squared_distance(z.iter().zip(&targets));
    let extrinsic = match params.extrinsic {
        ExtrinsicTerm::OneSided => one_sided,
        ExtrinsicTerm::TwoSided => {
            let other = mean_squared_distance(
                model
                    .surface_points()
                    .zip(&coverage)
                    .map(|(y, nearest)| (y, &nearest.point)),
            );
            0.5 * (one_sided + other)
        }
    };
    Ok(Linearisation {
        forest,
        targets,
        normals,
        coverage,
        terms: Terms {
            intrinsic,
            extrinsic,
        },
        paths_time,
        closest_time,
    })
}

/// Which way the deformed probe `z` lies on the model: +1 where its normals mostly agree with
/// the model's nearest ones, −1 where they mostly oppose them (a start that mirrors a symmetric
/// shape, or a probe meshed the other way round). `ClosestPoint::Facing` matches normals after
/// this sign, so that it charges for parts folded against the rest, not for a whole mirror.
/// `normals` are the probe's at `z` (`vertex_normals`).
pub(crate) fn orientation(model: &Model, z: &[[f64; 3]], normals: &[[f64; 3]]) -> f64 {
    let agreement: f64 = z
        .iter()
        .zip(normals)
        .map(|(&p, &n)| vec3::dot(n, model.normal_near(p)))
        .sum();
    if agreement >= 0.0 { 1.0 } else { -1.0 }
}

/// Why a two-sided fit cannot run without the probe's triangles.
const NO_PROBE_TRIANGLES: &str = "the two-sided extrinsic term needs the probe's triangles (the model's points are measured against the deformed probe's surface), and the probe has none";

fn mean_squared_residual(values: &[f64], reference: &[f64]) -> f64 {
    let sum: f64 = values
        .iter()
        .zip(reference)
        .map(|(d, r)| (d - r) * (d - r))
        .sum();
    sum / values.len() as f64
}

/// The mean of `‖p − q‖²` over the pairs.
fn mean_squared_distance<'a>(pairs: impl Iterator<Item = (&'a [f64; 3], &'a [f64; 3])>) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for (&p, &q) in pairs {
        let d = vec3::sub(p, q);
        sum += vec3::dot(d, d);
        count += 1;
    }
    sum / count as f64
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
    pub model: &'a Model,
    pub fixed: &'a Linearisation,
    pub lambda: f64,
    pub intrinsic: IntrinsicTerm,
    pub extrinsic: ExtrinsicTerm,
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
        model: &'a Model,
        fixed: &'a Linearisation,
        lambda: f64,
        params: &JointParams,
    ) -> Self {
        Self {
            probe,
            model,
            fixed,
            lambda,
            intrinsic: params.intrinsic,
            extrinsic: params.extrinsic,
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
        // The two-sided term is the mean of its halves: each half's gradient is halved.
        let half = match self.extrinsic {
            ExtrinsicTerm::OneSided => 1.0,
            ExtrinsicTerm::TwoSided => 0.5,
        };
        let mut extrinsic = 0.0;
        let scale = 2.0 * half * self.lambda / n as f64;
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
        let cost = match self.extrinsic {
            ExtrinsicTerm::OneSided => intrinsic + self.lambda * extrinsic / n as f64,
            ExtrinsicTerm::TwoSided => {
                let covered = self.coverage(z, &mut gradient);
                intrinsic + self.lambda * 0.5 * (extrinsic / n as f64 + covered)
            }
        };
        (cost, gradient)
    }

    /// The two-sided term's other half at the flattened `z`, `(1/M) Σ_k d²(y_k, Ẑ)` with each
    /// model point's place on the probe's triangles fixed (its corners and weights), and its
    /// gradient (with the half's weight λ/2) added to `gradient`.
    fn coverage(&self, z: &[f64], gradient: &mut [f64]) -> f64 {
        let m = self.fixed.coverage.len();
        let scale = self.lambda / m as f64;
        let mut sum = 0.0;
        for (y, nearest) in self.model.surface_points().zip(&self.fixed.coverage) {
            let mut d = vec3::scale(*y, -1.0);
            for (&corner, &weight) in nearest.corners.iter().zip(&nearest.weights) {
                let c = 3 * corner as usize;
                d = vec3::add(d, vec3::scale([z[c], z[c + 1], z[c + 2]], weight));
            }
            let pull = match nearest.normal {
                Some(n) => {
                    let along = vec3::dot(d, n);
                    sum += along * along;
                    vec3::scale(n, along)
                }
                None => {
                    sum += vec3::dot(d, d);
                    d
                }
            };
            for (&corner, &weight) in nearest.corners.iter().zip(&nearest.weights) {
                let c = 3 * corner as usize;
                for k in 0..3 {
                    gradient[c + k] += scale * weight * pull[k];
                }
            }
        }
        sum / m as f64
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
    use crate::model::ClosestPoint;
    use crate::model::tests::grid_surface;
    use crate::probe::tests::grid;
    use crate::probe::{Probe, Reference};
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

    /// A `kx` × `ky` grid of unit spacing at height `height(x, y)`, as a model.
    fn grid_model(kx: usize, ky: usize, height: impl FnMut(usize, usize) -> f64) -> Model {
        let (points, triangles) = grid_surface(kx, ky, height);
        Model::new(points, triangles).expect("sound")
    }

    fn params(
        intrinsic: IntrinsicTerm,
        extrinsic: ExtrinsicTerm,
        closest: ClosestPoint,
        misfit: Misfit,
    ) -> JointParams {
        JointParams {
            intrinsic,
            extrinsic,
            closest,
            misfit,
            ..JointParams::default()
        }
    }

    /// A probe folded over onto a slab (two planes 2 apart, facing away from each other):
    /// unsigned, the fold lies on the top and costs nothing; facing, the folded-back part faces
    /// down, so it is measured to the bottom plane, 2 away.
    #[test]
    fn a_fold_pays_only_when_closest_points_face_the_probe() {
        let slab = Model::new(
            vec![
                [-10.0, -10.0, 1.0],
                [10.0, -10.0, 1.0],
                [10.0, 10.0, 1.0],
                [-10.0, 10.0, 1.0],
                [-10.0, -10.0, -1.0],
                [10.0, -10.0, -1.0],
                [10.0, 10.0, -1.0],
                [-10.0, 10.0, -1.0],
            ],
            vec![[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]],
        )
        .expect("sound");
        let probe = grid(5);
        let lying: Vec<[f64; 3]> = probe
            .positions()
            .iter()
            .map(|p| [p[0], p[1], 1.0])
            .collect();
        // Folded along x = 2: the columns x = 3, 4 land on x = 1, 0, upside down.
        let folded: Vec<[f64; 3]> = lying
            .iter()
            .map(|p| [p[0].min(4.0 - p[0]), p[1], 1.0])
            .collect();
        let misfit = |rule, z: &[[f64; 3]]| {
            let params = params(
                IntrinsicTerm::Global,
                ExtrinsicTerm::OneSided,
                rule,
                Misfit::Point,
            );
            linearise(&probe, &slab, &params, z)
                .unwrap()
                .terms
                .extrinsic
        };
        assert_eq!(misfit(ClosestPoint::Surface, &lying), 0.0);
        assert_eq!(misfit(ClosestPoint::Facing, &lying), 0.0);
        assert_eq!(misfit(ClosestPoint::Surface, &folded), 0.0);
        // The 10 points of the folded-back columns at squared distance 4, of 25 (the fold's
        // own column, whose normals cancel, may go either way).
        let facing = misfit(ClosestPoint::Facing, &folded);
        assert!((1.6..=2.4 + 1e-12).contains(&facing), "{facing}");
        // The whole probe upside down is a mirror, not a fold: the start's sign takes it.
        let flipped: Vec<[f64; 3]> = lying.iter().map(|p| [4.0 - p[0], p[1], 1.0]).collect();
        assert_eq!(misfit(ClosestPoint::Facing, &flipped), 0.0);
    }

    /// The gradient of eqs. 25–29 (and of the two-sided term's other half) against central
    /// differences of σ, with 𝓘, Y* and the model points' places on the probe fixed at a
    /// randomly deformed grid over a bumpy model.
    #[test]
    fn gradient_agrees_with_finite_differences() {
        let probe = grid(5);
        let mut rng = SplitMix64::new(5);
        let bumpy = grid_model(7, 6, |_, _| 0.4 * rng.next_f64() - 0.2);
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
        for model in [flat_model(), bumpy] {
            for term in [IntrinsicTerm::Global, IntrinsicTerm::Local] {
                for extrinsic in [ExtrinsicTerm::OneSided, ExtrinsicTerm::TwoSided] {
                    for (rule, misfit) in [
                        (ClosestPoint::Surface, Misfit::Point),
                        (ClosestPoint::Surface, Misfit::Plane),
                        (ClosestPoint::InverseDistance { k: 3 }, Misfit::Point),
                        (ClosestPoint::Facing, Misfit::Plane),
                    ] {
                        let params = params(term, extrinsic, rule, misfit);
                        let fixed = linearise(&probe, &model, &params, &z).unwrap();
                        let problem = InnerProblem::new(&probe, &model, &fixed, 0.7, &params);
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
                            let numeric = (problem.evaluate(&plus).0 - problem.evaluate(&minus).0)
                                / (2.0 * h);
                            assert!(
                                (numeric - gradient[k]).abs() < 1e-6 * (1.0 + gradient[k].abs()),
                                "{term:?} {extrinsic:?} {rule:?} {misfit:?} coordinate {k}: {numeric} vs {}",
                                gradient[k]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_undeformed_probe_has_no_intrinsic_cost() {
        let probe = grid(4);
        let params = JointParams {
            extrinsic: ExtrinsicTerm::OneSided,
            ..JointParams::default()
        };
        let fixed = linearise(&probe, &flat_model(), &params, probe.positions()).unwrap();
        assert_eq!(fixed.terms.intrinsic, 0.0);
        // Every point is 1 below the model's plane (the one-sided term: the plane is larger).
        assert!((fixed.terms.extrinsic - 1.0).abs() < 1e-12);
    }

    /// A probe on itself fits exactly by either term.
    #[test]
    fn a_probe_on_itself_has_no_misfit_either_way() {
        let probe = grid(5);
        let model = Model::new(probe.positions().to_vec(), probe.triangles().to_vec()).unwrap();
        for extrinsic in [ExtrinsicTerm::OneSided, ExtrinsicTerm::TwoSided] {
            let params = JointParams {
                extrinsic,
                ..JointParams::default()
            };
            let fixed = linearise(&probe, &model, &params, probe.positions()).unwrap();
            assert_eq!(fixed.terms.extrinsic, 0.0, "{extrinsic:?}");
        }
    }

    /// A 3 × 3 probe lying on the first half of a 5 × 3 model: it fits one-sidedly at no
    /// misfit; the two-sided term adds the model points it leaves uncovered. All 15: the six
    /// at x = 3 and x = 4, at distances 1 and 2 from its edge x = 2, (3·1 + 3·4) / 15 = 1,
    /// halved. The default, as many as the probe's 9, (0..5, 0) and (0..4, 1): (1 + 4 + 1) / 9,
    /// halved. The first four, (0..4, 0): only (3, 0) is off the probe, by 1: 1/4, halved.
    #[test]
    fn a_probe_covering_part_of_the_model_pays_only_the_two_sided_term() {
        let probe = grid(3);
        let model = grid_model(5, 3, |_, _| 0.0);
        let term = |extrinsic, coverage_points| {
            let params = JointParams {
                extrinsic,
                coverage_points,
                ..JointParams::default()
            };
            linearise(&probe, &model, &params, probe.positions())
                .unwrap()
                .terms
                .extrinsic
        };
        assert_eq!(term(ExtrinsicTerm::OneSided, None), 0.0);
        for (coverage, expected) in [(Some(15), 0.5), (None, 1.0 / 3.0), (Some(4), 0.125)] {
            let got = term(ExtrinsicTerm::TwoSided, coverage);
            assert!((got - expected).abs() < 1e-12, "{coverage:?}: {got}");
        }
    }

    #[test]
    fn the_two_sided_term_needs_the_probes_triangles() {
        let grid = grid(3);
        let edges = grid.edges().to_vec();
        let bare = Probe::new(
            grid.positions().to_vec(),
            &edges,
            Vec::new(),
            Reference::Graph,
        )
        .unwrap();
        let params = JointParams {
            extrinsic: ExtrinsicTerm::TwoSided,
            ..JointParams::default()
        };
        let err = linearise(&bare, &flat_model(), &params, bare.positions())
            .err()
            .expect("refused");
        assert!(err.to_string().contains("probe's triangles"), "{err}");
    }
}
