//! The Pareto frontier of sections 3.1–3.2: the fit at each λ of a sweep, warm-started from
//! the previous λ (continuation), from every start; the scalar distances computed from it.

use crate::cost::{ExtrinsicTerm, Terms};
use crate::error::JointError;
use crate::fit::{FitProfile, JointParams, check_start, fit};
use crate::model::Model;
use crate::multiresolution::Multiresolution;
use crate::probe::Probe;

/// The default sweep: 13 values of λ (as the paper's Fig. 7), spaced evenly in log λ from
/// 10⁻² to 10², so λ = 1 (a unit of stretch weighs as much as a unit of misfit: both terms
/// are mean squared lengths) is the middle one.
pub fn default_lambdas() -> Vec<f64> {
    (0..13).map(|k| 10f64.powf(-2.0 + k as f64 / 3.0)).collect()
}

/// One point of the frontier: the best fit at one λ over the starts.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontierPoint {
    /// λ.
    pub lambda: f64,
    /// d_int and d_ext (mesh units squared).
    pub terms: Terms,
    /// Which start won.
    pub start: usize,
    /// Outer iterations of the winning fit.
    pub outer_iterations: usize,
    /// Whether it converged.
    pub converged: bool,
    /// The deformed probe.
    pub z: Vec<[f64; 3]>,
}

/// A sweep's points (in the order of the λ given) and the scale that makes them dimensionless.
#[derive(Debug, Clone, PartialEq)]
pub struct Frontier {
    /// One per λ.
    pub points: Vec<FrontierPoint>,
    /// The squared diameter of the probe (mesh units squared): d_int and d_ext divided by it
    /// are relative squared lengths, the same for a shape and a scaled copy of it.
    pub scale: f64,
    /// Where the time of all fits went, and how many fits and outer iterations there were.
    pub profile: FitProfile,
    /// Fits run (starts × λ values).
    pub fits: usize,
    /// Outer iterations over all fits.
    pub outer_iterations: usize,
}

impl Frontier {
    /// `(d_int, d_ext) / scale` of every point.
    pub fn normalized(&self) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .map(|p| {
                (
                    p.terms.intrinsic / self.scale,
                    p.terms.extrinsic / self.scale,
                )
            })
            .collect()
    }

    /// The points no other point dominates (lower or equal in both terms, lower in one),
    /// normalised, by increasing d_int (so decreasing d_ext); duplicates kept once.
    pub fn non_dominated(&self) -> Vec<(f64, f64)> {
        non_dominated(&self.normalized())
    }
}

/// The non-dominated subset of `points`, by increasing first coordinate.
pub fn non_dominated(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut kept: Vec<(f64, f64)> = Vec::new();
    for p in sorted {
        if kept.last().is_none_or(|last| p.1 < last.1) {
            kept.push(p);
        }
    }
    kept
}

/// The frontier over `lambdas` (each ≥ 0, in the order given; an increasing sweep is the
/// continuation the paper's closing paragraph suggests): from each start, each λ starts from
/// the previous λ's fit; at each λ the start of least `d_int + λ d_ext` wins.
pub fn frontier(
    probe: &Probe,
    model: &Model,
    starts: &[Vec<[f64; 3]>],
    lambdas: &[f64],
    params: &JointParams,
) -> Result<Frontier, JointError> {
    sweep(probe, None, model, starts, lambdas, params)
}

/// [`frontier`] with a coarse level: at each λ the coarse probe is fitted first (from its own
/// previous λ) and its motion carried to the probe, which starts from there. The coarse level
/// only places the probe, and it has no triangles for the two-sided term's model points to be
/// measured against, so it is fitted by the one-sided term whatever `params.extrinsic` is;
/// the probe's own fit uses `params` as given.
pub fn frontier_multiresolution(
    probe: &Probe,
    levels: &Multiresolution,
    model: &Model,
    starts: &[Vec<[f64; 3]>],
    lambdas: &[f64],
    params: &JointParams,
) -> Result<Frontier, JointError> {
    sweep(probe, Some(levels), model, starts, lambdas, params)
}

fn sweep(
    probe: &Probe,
    levels: Option<&Multiresolution>,
    model: &Model,
    starts: &[Vec<[f64; 3]>],
    lambdas: &[f64],
    params: &JointParams,
) -> Result<Frontier, JointError> {
    if starts.is_empty() {
        return Err(JointError::Empty("the frontier needs at least one start"));
    }
    if lambdas.is_empty() {
        return Err(JointError::Empty("the frontier needs at least one λ"));
    }
    for start in starts {
        check_start(probe, start)?;
    }
    let coarse_params = JointParams {
        extrinsic: ExtrinsicTerm::OneSided,
        coverage_points: None,
        ..*params
    };
    let mut points: Vec<Option<FrontierPoint>> = vec![None; lambdas.len()];
    let mut profile = FitProfile::default();
    let mut outer_iterations = 0;
    for (s, start) in starts.iter().enumerate() {
        let mut z = start.clone();
        let mut coarse_z = levels.map(|l| start[..l.coarse().n_points()].to_vec());
        for (k, &lambda) in lambdas.iter().enumerate() {
            if let (Some(levels), Some(before)) = (levels, coarse_z.as_mut()) {
                let coarse = fit(levels.coarse(), model, before, lambda, &coarse_params)?;
                profile = profile.plus(&coarse.profile);
                outer_iterations += coarse.outer_iterations;
                z = levels.carry(&z, before, &coarse.z);
                *before = coarse.z;
            }
            let fitted = fit(probe, model, &z, lambda, params)?;
            profile = profile.plus(&fitted.profile);
            outer_iterations += fitted.outer_iterations;
            let better = points[k]
                .as_ref()
                .is_none_or(|p| fitted.terms.cost(lambda) < p.terms.cost(lambda));
            if better {
                points[k] = Some(FrontierPoint {
                    lambda,
                    terms: fitted.terms,
                    start: s,
                    outer_iterations: fitted.outer_iterations,
                    converged: fitted.converged,
                    z: fitted.z.clone(),
                });
            }
            z = fitted.z;
        }
    }
    let diameter = probe.diameter();
    Ok(Frontier {
        points: points
            .into_iter()
            .map(|p| p.expect("every λ fitted"))
            .collect(),
        scale: if diameter > 0.0 {
            diameter * diameter
        } else {
            1.0
        },
        profile,
        fits: starts.len() * lambdas.len(),
        outer_iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominated_points_are_dropped() {
        let points = [
            (0.0, 5.0),
            (1.0, 3.0),
            (1.5, 3.5),
            (2.0, 1.0),
            (2.0, 1.0),
            (3.0, 1.0),
        ];
        assert_eq!(
            non_dominated(&points),
            vec![(0.0, 5.0), (1.0, 3.0), (2.0, 1.0)]
        );
    }

    /// The coarse level has no triangles; with the two-sided term it is fitted one-sidedly,
    /// and the probe's own two-sided fit still brings a probe half a unit below its model
    /// onto it.
    #[test]
    fn a_two_sided_frontier_runs_with_a_coarse_level() {
        let probe = crate::probe::tests::grid(4);
        let (points, triangles) = crate::model::tests::grid_surface(4, 4, |_, _| 0.0);
        let model = Model::new(points, triangles).unwrap();
        let levels =
            Multiresolution::new(&probe, 6, &[[0, 1], [1, 2], [2, 3], [0, 4], [1, 5], [4, 5]])
                .unwrap();
        let below: Vec<[f64; 3]> = probe
            .positions()
            .iter()
            .map(|p| [p[0], p[1], p[2] - 0.5])
            .collect();
        let params = JointParams {
            extrinsic: ExtrinsicTerm::TwoSided,
            ..JointParams::default()
        };
        let f = frontier_multiresolution(&probe, &levels, &model, &[below], &[1.0, 10.0], &params)
            .unwrap();
        let last = f.points.last().unwrap();
        assert!(last.terms.extrinsic < 1e-3 * 0.25, "{:?}", last.terms);
    }

    #[test]
    fn the_default_sweep_has_lambda_one_in_the_middle() {
        let l = default_lambdas();
        assert_eq!(l.len(), 13);
        assert!((l[6] - 1.0).abs() < 1e-12);
        assert!((l[0] - 0.01).abs() < 1e-15 && (l[12] - 100.0).abs() < 1e-9);
    }
}
