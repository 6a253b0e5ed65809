//! The iteration of section 4.3: fix the closest points Y*(Z) and the shortest paths 𝓘(Z),
//! decrease σ of eq. 30 by nonlinear conjugate gradients or L-BFGS (argmin's), repeat until Z
//! stops moving.

use std::time::{Duration, Instant};

use argmin::core::{CostFunction, Error, Executor, Gradient};
use argmin::solver::conjugategradient::NonlinearConjugateGradient;
use argmin::solver::conjugategradient::beta::PolakRibierePlus;
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;

use crate::cost::{
    ExtrinsicTerm, InnerProblem, IntrinsicTerm, Linearisation, Misfit, Terms, flatten, linearise,
    unflatten,
};
use crate::error::JointError;
use crate::model::{ClosestPoint, Model};
use crate::probe::Probe;

/// The minimiser of the inner problem (step 3 of section 4.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Solver {
    /// Nonlinear conjugate gradients (Polak–Ribière+, More–Thuente line search with c₂ = 0.1):
    /// the paper's choice, and the default.
    ConjugateGradient,
    /// L-BFGS (memory 7, More–Thuente line search with c₂ = 0.9).
    Lbfgs,
}

impl Solver {
    /// The config name: `"conjugate-gradient"` or `"lbfgs"`.
    pub fn name(&self) -> &'static str {
        match self {
            Solver::ConjugateGradient => "conjugate-gradient",
            Solver::Lbfgs => "lbfgs",
        }
    }
}

/// How one fit runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointParams {
    /// Which intrinsic term (default the global one of eq. 24).
    pub intrinsic: IntrinsicTerm,
    /// Which extrinsic term (default the two-sided one; `ExtrinsicTerm` says why, and
    /// `ExtrinsicTerm::OneSided` is the paper's eq. 19).
    pub extrinsic: ExtrinsicTerm,
    /// The two-sided term's model points: the first this many of those on its triangles
    /// (`None`: as many as the probe has points). A model in farthest-point order (the
    /// runner's) makes a prefix a coarser sampling, so the default measures both halves at the
    /// probe's resolution, each half as many closest-point queries.
    pub coverage_points: Option<usize>,
    /// How y* is found (default the exact closest point on the model's triangles that face
    /// the way the deformed probe does there).
    pub closest: ClosestPoint,
    /// How the inner problem models the misfit around y* (default point-to-plane).
    pub misfit: Misfit,
    /// The inner minimiser.
    pub solver: Solver,
    /// Most outer iterations (updates of Y* and 𝓘) per λ.
    pub max_outer: usize,
    /// Most solver iterations per outer iteration.
    pub max_inner: usize,
    /// Stop when the RMS change of Z in an outer iteration is below this share of the probe's
    /// diameter (default 10⁻³: about 1% of the spacing of 100 probe samples on a body-like
    /// shape; on the benchmark's first five pairs the λ-norm is then within 4–24% of its value
    /// at 10⁻⁵, in a quarter of the time or less).
    pub tolerance: f64,
    /// Accept a new Z only if the true cost (with Y* and 𝓘 recomputed there) fell, halving the
    /// step up to four times otherwise (the paper's optional safeguard; on by default because
    /// without it a full step raised the true cost in 23% of outer iterations, 269 of 1172 over
    /// the joint bench's seven TOSCA frontiers: `FitProfile::rises`, which
    /// `JOINT_SAFEGUARD=0 cargo bench -p joint` prints). Off, every step is taken as in the
    /// paper and the best iterate is returned.
    pub safeguard: bool,
}

impl Default for JointParams {
    fn default() -> Self {
        Self {
            intrinsic: IntrinsicTerm::Global,
            extrinsic: ExtrinsicTerm::TwoSided,
            coverage_points: None,
            closest: ClosestPoint::Facing,
            misfit: Misfit::Plane,
            solver: Solver::ConjugateGradient,
            max_outer: 30,
            max_inner: 10,
            tolerance: 1e-3,
            safeguard: true,
        }
    }
}

impl JointParams {
    /// Checks every field's range.
    pub fn check(&self) -> Result<(), JointError> {
        let bad = |name, value: String, expected| {
            Err(JointError::Parameter {
                name,
                value,
                expected,
            })
        };
        // Each outer iteration is an all-pairs Dijkstra on the probe: beyond ten thousand a
        // λ's fit takes hours, which is an error of the config, not a wish.
        if self.max_outer == 0 || self.max_outer > 10_000 {
            return bad(
                "max_outer",
                self.max_outer.to_string(),
                "between 1 and 10000",
            );
        }
        if self.max_inner == 0 || self.max_inner > 10_000 {
            return bad(
                "max_inner",
                self.max_inner.to_string(),
                "between 1 and 10000",
            );
        }
        // A share of the probe's diameter: at 1 or more every fit stops at once.
        if !(self.tolerance >= 0.0 && self.tolerance < 1.0) {
            return bad("tolerance", self.tolerance.to_string(), "in [0, 1)");
        }
        if self.coverage_points == Some(0) {
            return bad("coverage_points", "0".into(), "at least 1 model point");
        }
        if let ClosestPoint::InverseDistance { k } = self.closest
            && !(1..=64).contains(&k)
        {
            return bad("k", k.to_string(), "between 1 and 64 nearest points");
        }
        Ok(())
    }
}

/// Where a fit's time went.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FitProfile {
    /// All-pairs Dijkstra on the deformed probe (step 2 of section 4.3).
    pub shortest_paths: Duration,
    /// Closest points on the model (step 1).
    pub closest_points: Duration,
    /// The inner solver (step 3: path-tensor products and line searches).
    pub inner: Duration,
    /// Evaluations of σ and its gradient by the inner solver.
    pub evaluations: usize,
    /// Outer iterations whose full step raised the true cost (with Y* and 𝓘 recomputed at the
    /// new Z): the steps the safeguard halves, or without it takes.
    pub rises: usize,
}

impl FitProfile {
    fn add(&mut self, fixed: &Linearisation) {
        self.shortest_paths += fixed.paths_time;
        self.closest_points += fixed.closest_time;
    }

    /// The sum of two profiles.
    pub fn plus(&self, other: &FitProfile) -> FitProfile {
        FitProfile {
            shortest_paths: self.shortest_paths + other.shortest_paths,
            closest_points: self.closest_points + other.closest_points,
            inner: self.inner + other.inner,
            evaluations: self.evaluations + other.evaluations,
            rises: self.rises + other.rises,
        }
    }
}

/// The result of fitting the probe to the model at one λ.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The deformed probe Z (N points, mesh units).
    pub z: Vec<[f64; 3]>,
    /// The true d_int and d_ext at Z (mesh units squared).
    pub terms: Terms,
    /// Outer iterations run.
    pub outer_iterations: usize,
    /// Whether Z stopped moving (or no step lowered the true cost) within `max_outer`.
    pub converged: bool,
    /// Where the time went.
    pub profile: FitProfile,
}

/// A borrowed problem, so that the best point survives a solver that stops with an error.
struct Shared<'p, 'a>(&'p InnerProblem<'a>);

impl CostFunction for Shared<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, Error> {
        self.0.cost(z)
    }
}

impl Gradient for Shared<'_, '_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, z: &Vec<f64>) -> Result<Vec<f64>, Error> {
        self.0.gradient(z)
    }
}

/// Step 3: a Z that decreases σ of eq. 30 from `z` (or `z` itself if none is found).
fn inner_step(
    probe: &Probe,
    model: &Model,
    fixed: &Linearisation,
    lambda: f64,
    z: &[[f64; 3]],
    params: &JointParams,
    profile: &mut FitProfile,
) -> Vec<[f64; 3]> {
    let started = Instant::now();
    let problem = InnerProblem::new(probe, model, fixed, lambda, params);
    let start = flatten(z);
    let (cost, _) = problem.evaluate(&start);
    let iterations = params.max_inner as u64;
    // An error (a line search that finds no decrease: z is already a minimum) leaves the best
    // point the solver evaluated, which `best` holds.
    let _ = match params.solver {
        Solver::ConjugateGradient => {
            let search = MoreThuenteLineSearch::new()
                .with_c(1e-4, 0.1)
                .expect("valid constants");
            let solver = NonlinearConjugateGradient::new(search, PolakRibierePlus::new())
                .restart_iters(3 * probe.n_points() as u64);
            Executor::new(Shared(&problem), solver)
                .configure(|state| state.param(start).max_iters(iterations))
                .timer(false)
                .run()
                .map(|_| ())
        }
        Solver::Lbfgs => {
            let search = MoreThuenteLineSearch::new()
                .with_c(1e-4, 0.9)
                .expect("valid constants");
            let solver = LBFGS::new(search, 7);
            Executor::new(Shared(&problem), solver)
                .configure(|state| state.param(start).max_iters(iterations))
                .timer(false)
                .run()
                .map(|_| ())
        }
    };
    profile.evaluations += problem.evaluations.get();
    let best = problem.best.into_inner();
    profile.inner += started.elapsed();
    if best.0 < cost {
        unflatten(&best.1)
    } else {
        z.to_vec()
    }
}

/// Fits the probe to the model at `lambda` from the start `z` (N points): the iteration of
/// section 4.3. Returns the iterate of least true cost.
pub fn fit(
    probe: &Probe,
    model: &Model,
    z: &[[f64; 3]],
    lambda: f64,
    params: &JointParams,
) -> Result<Fit, JointError> {
    params.check()?;
    check_start(probe, z)?;
    if !(lambda.is_finite() && lambda >= 0.0) {
        return Err(JointError::Parameter {
            name: "lambda",
            value: lambda.to_string(),
            expected: "a finite number ≥ 0",
        });
    }
    let mut profile = FitProfile::default();
    let mut relinearise = |z: &[[f64; 3]]| {
        let fixed = linearise(probe, model, params, z)?;
        profile.add(&fixed);
        Ok::<_, JointError>(fixed)
    };
    let mut z = z.to_vec();
    let mut here = relinearise(&z)?;
    let mut best = (here.terms, z.clone());
    let tolerance = params.tolerance * probe.diameter();
    let mut converged = false;
    let mut outer_iterations = 0;
    let mut inner_profile = FitProfile::default();
    while outer_iterations < params.max_outer {
        outer_iterations += 1;
        let mut next = inner_step(probe, model, &here, lambda, &z, params, &mut inner_profile);
        let mut there = relinearise(&next)?;
        if there.terms.cost(lambda) >= here.terms.cost(lambda) {
            inner_profile.rises += 1;
        }
        if params.safeguard {
            let mut halvings = 0;
            while there.terms.cost(lambda) >= here.terms.cost(lambda) && halvings < 4 {
                halvings += 1;
                next = z
                    .iter()
                    .zip(&next)
                    .map(|(a, b)| std::array::from_fn(|m| 0.5 * (a[m] + b[m])))
                    .collect();
                there = relinearise(&next)?;
            }
            if there.terms.cost(lambda) >= here.terms.cost(lambda) {
                converged = true;
                break;
            }
        }
        let moved = rms_change(&z, &next);
        z = next;
        here = there;
        if here.terms.cost(lambda) < best.0.cost(lambda) {
            best = (here.terms, z.clone());
        }
        if moved <= tolerance {
            converged = true;
            break;
        }
    }
    Ok(Fit {
        z: best.1,
        terms: best.0,
        outer_iterations,
        converged,
        profile: profile.plus(&inner_profile),
    })
}

/// The true d_int and d_ext of `z` (shortest paths and closest points computed at `z`).
pub fn terms(
    probe: &Probe,
    model: &Model,
    z: &[[f64; 3]],
    params: &JointParams,
) -> Result<Terms, JointError> {
    check_start(probe, z)?;
    Ok(linearise(probe, model, params, z)?.terms)
}

pub(crate) fn check_start(probe: &Probe, z: &[[f64; 3]]) -> Result<(), JointError> {
    if z.len() != probe.n_points() {
        return Err(JointError::StartSize {
            given: z.len(),
            expected: probe.n_points(),
        });
    }
    if let Some(index) = z.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(JointError::NotFinite {
            what: "start point",
            index,
        });
    }
    Ok(())
}

fn rms_change(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(p, q)| (0..3).map(|m| (p[m] - q[m]) * (p[m] - q[m])).sum::<f64>())
        .sum();
    (sum / a.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::probe::tests::grid;

    /// A plane at height `h` over the grid.
    fn plane(h: f64) -> Model {
        let points = vec![
            [-10.0, -10.0, h],
            [20.0, -10.0, h],
            [20.0, 20.0, h],
            [-10.0, 20.0, h],
        ];
        Model::new(points, vec![[0, 1, 2], [0, 2, 3]]).expect("sound")
    }

    /// Started with every point moved at random (a tenth of the spacing), the probe finds its
    /// way back onto itself: both terms fall by orders of magnitude from the start's. (From
    /// the optimum itself a solver that did nothing would pass, since `fit` returns the best
    /// iterate it saw.)
    #[test]
    fn the_probe_fits_itself_from_a_perturbed_start() {
        let probe = grid(5);
        let model = Model::new(probe.positions().to_vec(), probe.triangles().to_vec()).unwrap();
        let mut rng = mesh::SplitMix64::new(7);
        let start: Vec<[f64; 3]> = probe
            .positions()
            .iter()
            .map(|p| p.map(|c| c + 0.1 * (rng.next_f64() - 0.5)))
            .collect();
        let tight = |solver| JointParams {
            solver,
            tolerance: 1e-6,
            max_outer: 100,
            ..JointParams::default()
        };
        for solver in [Solver::ConjugateGradient, Solver::Lbfgs] {
            let first = terms(&probe, &model, &start, &tight(solver)).unwrap();
            let fitted = fit(&probe, &model, &start, 1.0, &tight(solver)).unwrap();
            let (before, after) = (
                first.intrinsic + first.extrinsic,
                fitted.terms.intrinsic + fitted.terms.extrinsic,
            );
            assert!(before > 1e-4, "{solver:?}: the start is off ({before})");
            assert!(
                after < 1e-3 * before,
                "{solver:?}: cost {after} from {before} at the start: {:?}",
                fitted.terms
            );
        }
    }

    /// A flat probe one unit below a parallel plane: any λ moves it up rigidly, all the way,
    /// since translation costs no stretch (one-sidedly: the plane is larger than the probe,
    /// so the two-sided term would also stretch it).
    #[test]
    fn a_rigid_translation_is_found_at_every_lambda() {
        let probe = grid(5);
        let model = plane(1.0);
        for lambda in [0.01, 1.0, 100.0] {
            for solver in [Solver::ConjugateGradient, Solver::Lbfgs] {
                let params = JointParams {
                    solver,
                    extrinsic: ExtrinsicTerm::OneSided,
                    ..JointParams::default()
                };
                let fit = fit(&probe, &model, probe.positions(), lambda, &params).unwrap();
                assert!(
                    fit.terms.extrinsic < 1e-6,
                    "{lambda} {solver:?}: {:?}",
                    fit.terms
                );
                assert!(
                    fit.terms.intrinsic < 1e-8,
                    "{lambda} {solver:?}: {:?}",
                    fit.terms
                );
            }
        }
    }

    /// A 3 × 3 probe on the first half of a 5 × 3 plane: one-sidedly it already fits, so it
    /// stays; two-sidedly it is stretched towards the uncovered half at large λ, trading
    /// stretch for coverage, and less so at small λ.
    #[test]
    fn the_two_sided_term_stretches_a_partial_probe_over_the_model() {
        let probe = grid(3);
        let (points, triangles) = crate::model::tests::grid_surface(5, 3, |_, _| 0.0);
        let model = Model::new(points, triangles).unwrap();
        let with = |extrinsic, lambda| {
            let params = JointParams {
                extrinsic,
                tolerance: 1e-6,
                max_outer: 200,
                ..JointParams::default()
            };
            fit(&probe, &model, probe.positions(), lambda, &params).unwrap()
        };
        let still = with(ExtrinsicTerm::OneSided, 100.0);
        assert_eq!(still.z, probe.positions());
        let start = terms(
            &probe,
            &model,
            probe.positions(),
            &JointParams {
                extrinsic: ExtrinsicTerm::TwoSided,
                ..JointParams::default()
            },
        )
        .unwrap();
        let (loose, tight) = (
            with(ExtrinsicTerm::TwoSided, 0.1),
            with(ExtrinsicTerm::TwoSided, 100.0),
        );
        assert!(
            tight.terms.extrinsic < 0.2 * start.extrinsic,
            "{:?} from {start:?}",
            tight.terms
        );
        assert!(
            tight.terms.intrinsic > loose.terms.intrinsic,
            "{tight:?} {loose:?}"
        );
        assert!(
            loose.terms.extrinsic > tight.terms.extrinsic,
            "{tight:?} {loose:?}"
        );
        let reach = tight.z.iter().map(|p| p[0]).fold(f64::MIN, f64::max);
        assert!(reach > 3.0, "the probe reaches x = {reach}");
    }

    #[test]
    fn bad_starts_and_parameters_are_refused() {
        let probe = grid(3);
        let model = plane(0.0);
        let d = JointParams::default();
        assert!(fit(&probe, &model, &[[0.0; 3]; 2], 1.0, &d).is_err());
        assert!(fit(&probe, &model, probe.positions(), -1.0, &d).is_err());
        let zero = JointParams { max_inner: 0, ..d };
        let err = fit(&probe, &model, probe.positions(), 1.0, &zero).unwrap_err();
        assert!(err.to_string().contains("max_inner"), "{err}");
    }
}
