//! Generalized multidimensional scaling (Bronstein, Bronstein and Kimmel, PNAS 103(5), 2006):
//! the embedding of a probe's samples into the model surface with the least distortion of
//! geodesic distances,
//!
//! `min_U σ(U) = Σ_{i<j} c(d_Y(u_i, u_j) − d_X(x_i, x_j))`, `c(r) = |r|^p` (p = 2: the stress),
//!
//! over points `u_i` given by a triangle and barycentric coordinates.
//!
//! The minimisation moves one point at a time with the others fixed (the block coordinate
//! descent of the GMDS papers): a Newton step in the triangle's two coordinates, whose Hessian
//! keeps the curvature of each distance only where it majorises (residual > 0, as SMACOF does),
//! walked along a straight line across edges into the unfolded neighbouring triangles, and
//! halved until the point's own stress decreases (Armijo), so the total stress never rises. A
//! point on a sample takes its step in the triangle of its fan that the step points into (every
//! fan triangle where none does), so it cannot be trapped there. Discrete moves alternate with
//! the continuous ones: swaps of the coarsest points, and where asked (`jumps`) each point's
//! jump to the sample that minimises its stress.
//!
//! Local minima decide GMDS (left–right flips, swapped limbs): starts come from intrinsic
//! information only ([`crate::start`]: the shapes' extremities matched by a pruned exhaustive
//! search, every other point placed by its distances to them: the coarse level, and the fine
//! points interpolated from it). The best-scored `n_starts` are refined, and exchanges of two
//! of the coarsest points alternate with the continuous moves (the move that undoes two
//! swapped extremities); the lowest stress wins.
//!
//! The stress is weighted by `w_ij = (s / δ_ij)²` by default (elastic scaling, McGee 1966: each
//! pair counts by its relative distortion `(d − δ) / δ`). A bent pose stretches geodesics
//! roughly in proportion to their length, so a pair's residual has a spread proportional to δ
//! and the inverse-variance weight is `1 / δ²`; uniform weights let a few long, noisy
//! distances between extremities pull the whole embedding, and Sammon's `s / δ` is halfway.
//! Measured with `cargo bench -p gmds` (26 TOSCA pose pairs): mean correspondence error 2.74%
//! with elastic weights, 3.06% with Sammon's; the held-out Sumner pairs 2.24% against 2.59%.

use ndarray::{ArrayView2, Axis};

use crate::error::GmdsError;
use crate::interpolation::{Interpolation, quadratic, quadratic_gradient};
use crate::model::{Model, SurfacePoint};
use crate::start::{Cost, Fit, Placement, StartSearch, farthest_order, most_eccentric, starts};

/// GMDS parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GmdsParams {
    /// Probe points: the first `n_probe` samples of the probe (farthest-point order). The paper:
    /// 100.
    pub n_probe: usize,
    /// How distances between interior points are interpolated.
    pub interpolation: Interpolation,
    /// The exponent p of the distortion (2: least squares; large p approaches the sup of the
    /// paper's eq. 12).
    pub norm: f64,
    /// The weights `w_ij` of the stress.
    pub weighting: Weighting,
    /// Whether the distance includes the cross term dis(φ, ψ) of eq. 13.
    pub cross_term: bool,
    /// Probe extremities matched (its first farthest-point samples from its most eccentric
    /// point): the coarse level.
    pub n_extremities: usize,
    /// Model extremities they may go to.
    pub n_model_extremities: usize,
    /// Assignments of extremities placed in full and scored by the stress of every point.
    pub n_assignments: usize,
    /// Assignments the search keeps (0: `n_assignments`). Beyond `n_assignments`, each one's
    /// first `n_prefix` probe points are placed in sequence, and the `n_assignments` of least
    /// stress among those points are placed in full.
    pub n_searched: usize,
    /// Probe points (the extremities and the next in farthest-point order) that rank the
    /// searched assignments.
    pub n_prefix: usize,
    /// Starts refined (the best scored), per direction (of each placement with "both").
    pub n_starts: usize,
    /// Probe points of the coarse level (0: none). With a coarse level, every assignment's
    /// placement of these points (the coarsest in farthest-point order from the most eccentric
    /// point) is refined alone first, the starts are ranked by that stress, and the other
    /// points of the best `n_starts` are placed from the refined coarse points (the GMDS
    /// papers' multiresolution). Without one, starts are ranked by the unrefined stress of all
    /// points placed from the extremities.
    pub n_coarse: usize,
    /// Whether refinement rounds end with a sweep of jumps: each point moved to the sample of
    /// least stress if that is lower (a move out of a local minimum that a continuous step
    /// cannot leave). [`embed_from`] always jumps.
    pub jumps: bool,
    /// How starts place the probe's points from an assignment of the extremities.
    pub placement: Placement,
    /// Sequential placement fits each point against the extremities and its `n_anchors`
    /// nearest placed points (0: all placed points).
    pub n_anchors: usize,
    /// Weight of each extremity's distance-distribution bound in the assignment search.
    pub histogram_weight: f64,
    /// Most sweeps (each moves every point once) per round of continuous moves.
    pub max_iterations: usize,
    /// Relative stress decrease of a sweep below which a round has converged.
    pub tolerance: f64,
}

impl Default for GmdsParams {
    /// The paper's 100 probe points; three-point interpolation (half bilinear's error on short
    /// distances, see the crate docs); p = 2, the norm the GMDS papers minimise (p large is
    /// noisier: one misplaced point decides it); elastic weights (see the module docs); the
    /// cross term on, as eq. 12 has it. Six probe extremities are the tips of a body (four
    /// limbs, head, tail). Sixteen model extremities: the model's farthest-point order takes
    /// other points (ears, elbows) before some tips, and with twelve a tip of dog2 was missing
    /// (the true image of dog1's was the 14th). The search's cost adds each extremity's
    /// distance-distribution bound at weight 1, the bound as it is: without it the
    /// stress among six extremities ties the four legs' permutations, and the true assignment
    /// of dog1 → dog2 was not among the 32 kept. The search keeps 128, ranked by their first
    /// 15 points placed in sequence (the six tips and nine more: a few near each tip), and the
    /// best 32 are placed in full: with the search's cost alone choosing the 32, dog1 → dog2
    /// ended in a wrong basin (bench: mean error 3.15% against 3.06%, the dogs 4.49% against
    /// 3.71%; 512 searched gave 3.05%, 16 placed in full 3.26%; these search figures, and the
    /// ones below, were measured with Sammon weights: `GMDS_WEIGHTING=sammon`).
    /// 32 placed in full keep each one's mirror image and the near-ties between limbs; four of
    /// them are refined (a direction at 100 into 1000 takes about 6 fast-marching fields of
    /// david0, the crate docs' currency). Sequential
    /// placement against all placed points: near points decide how a limb is turned. No
    /// coarse level and no jumps: on 26 TOSCA pose pairs the coarse level ranked starts worse
    /// (mean error 6.22% against 5.63% with the first search) and jumps gained little (5.51%)
    /// for about three times the time (the bench with `GMDS_COARSE=20`, `GMDS_JUMPS=1`).
    fn default() -> Self {
        Self {
            n_probe: 100,
            interpolation: Interpolation::ThreePoint,
            norm: 2.0,
            weighting: Weighting::Elastic,
            cross_term: true,
            n_extremities: 6,
            n_model_extremities: 16,
            n_assignments: 32,
            n_searched: 128,
            n_prefix: 15,
            n_starts: 4,
            n_coarse: 0,
            jumps: false,
            placement: Placement::Sequential,
            n_anchors: 0,
            histogram_weight: 1.0,
            max_iterations: 100,
            tolerance: 1e-4,
        }
    }
}

impl GmdsParams {
    /// Checks every parameter's range.
    pub fn check(&self) -> Result<(), GmdsError> {
        let bad = |name, value: String, expected| {
            Err(GmdsError::Parameter {
                name,
                value,
                expected,
            })
        };
        if self.n_probe < 3 {
            return bad("n_probe", self.n_probe.to_string(), "at least 3");
        }
        if !(self.norm >= 2.0 && self.norm <= 64.0) {
            return bad("norm", self.norm.to_string(), "between 2 and 64");
        }
        if self.n_extremities < 2 {
            return bad(
                "n_extremities",
                self.n_extremities.to_string(),
                "at least 2",
            );
        }
        if self.n_model_extremities < self.n_extremities {
            return bad(
                "n_model_extremities",
                self.n_model_extremities.to_string(),
                "at least n_extremities",
            );
        }
        // The pruned search may visit every injective assignment, M! / (M − E)!: the default
        // (E = 6 of M = 16) is 5.8e6, and the bound keeps a pair's search to minutes.
        let assignments = (0..self.n_extremities)
            .map(|k| self.n_model_extremities.saturating_sub(k) as f64)
            .product::<f64>();
        if assignments > MAX_ASSIGNMENTS {
            return bad(
                "n_extremities",
                format!(
                    "{} (with n_model_extremities = {}: {assignments:.2e} assignments to search)",
                    self.n_extremities, self.n_model_extremities
                ),
                "at most 1e9 assignments, n_model_extremities! / (n_model_extremities - n_extremities)!",
            );
        }
        if self.n_assignments == 0 || self.n_assignments > MAX_KEPT {
            return bad(
                "n_assignments",
                self.n_assignments.to_string(),
                "between 1 and 4096",
            );
        }
        if self.n_searched > MAX_KEPT {
            return bad("n_searched", self.n_searched.to_string(), "at most 4096");
        }
        if self.n_searched != 0 && self.n_searched < self.n_assignments {
            return bad(
                "n_searched",
                self.n_searched.to_string(),
                "0 or at least n_assignments",
            );
        }
        if self.n_prefix <= self.n_extremities {
            return bad("n_prefix", self.n_prefix.to_string(), "above n_extremities");
        }
        if self.n_starts == 0 || self.n_starts > self.n_assignments {
            return bad(
                "n_starts",
                self.n_starts.to_string(),
                "between 1 and n_assignments",
            );
        }
        if self.n_coarse != 0
            && (self.n_coarse < 2 * self.n_extremities || self.n_coarse > self.n_probe)
        {
            return bad(
                "n_coarse",
                self.n_coarse.to_string(),
                "0, or from twice n_extremities to n_probe",
            );
        }
        // The distribution cost is of the order of the stress among the extremities: a weight
        // far beyond 1 leaves the stress no say, and one near the largest float makes every
        // cost infinite.
        if !(0.0..=MAX_HISTOGRAM_WEIGHT).contains(&self.histogram_weight) {
            return bad(
                "histogram_weight",
                self.histogram_weight.to_string(),
                "from 0 to 1e6",
            );
        }
        if self.max_iterations == 0 || self.max_iterations > MAX_SWEEPS {
            return bad(
                "max_iterations",
                self.max_iterations.to_string(),
                "between 1 and 100000",
            );
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return bad("tolerance", self.tolerance.to_string(), "in (0, 1)");
        }
        Ok(())
    }
}

/// The most assignments [`GmdsParams::check`] lets the extremity search visit.
const MAX_ASSIGNMENTS: f64 = 1e9;
/// The most assignments kept by the search or placed in full.
const MAX_KEPT: usize = 4096;
/// The largest distribution-cost weight.
const MAX_HISTOGRAM_WEIGHT: f64 = 1e6;
/// The most sweeps of a round.
const MAX_SWEEPS: usize = 100_000;

/// The weights of the stress's pairs, by their probe distance δ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Weighting {
    /// `w = 1`: the GMDS papers' stress.
    #[default]
    Uniform,
    /// `w = s / δ` (s the probe's diameter): Sammon's weights.
    Sammon,
    /// `w = (s / δ)²`: elastic scaling's weights, under which each pair counts by its relative
    /// distortion, so short distances are asked to be kept as well in proportion as long ones.
    Elastic,
}

impl Weighting {
    /// The name in configs.
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Uniform => "uniform",
            Weighting::Sammon => "sammon",
            Weighting::Elastic => "elastic",
        }
    }

    /// The weighting of a name, as [`Weighting::name`] gives it.
    pub fn from_name(name: &str) -> Option<Self> {
        [Weighting::Uniform, Weighting::Sammon, Weighting::Elastic]
            .into_iter()
            .find(|w| w.name() == name)
    }

    fn weight(self, delta: f64, scale: f64) -> f64 {
        match self {
            Weighting::Uniform => 1.0,
            Weighting::Sammon if delta > 0.0 => scale / delta,
            Weighting::Elastic if delta > 0.0 => (scale / delta).powi(2),
            Weighting::Sammon | Weighting::Elastic => 0.0,
        }
    }
}

/// An embedding of a probe into a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Embedding {
    /// Where each probe point went.
    pub points: Vec<SurfacePoint>,
    /// The weighted stress minimised, `Σ_{i<j} w_ij |d_Y(u_i, u_j) − d_X(x_i, x_j)|^p`.
    pub stress: f64,
    /// The unweighted distortion `(mean_{i<j} |d_Y(u_i, u_j) − d_X(x_i, x_j)|^p)^(1/p)` (mesh
    /// units): eq. 12's dis φ with the sup replaced by the Lp mean.
    pub distortion: f64,
    /// Sweeps of the winning start, both levels.
    pub iterations: usize,
    /// Whether the winning start met the tolerance at the fine level.
    pub converged: bool,
    /// Which start won (0 is the best descriptor match).
    pub start: usize,
}

/// Embeds a probe, given by its `n × n` geodesic distances (n ≥ `params.n_probe`; its first
/// `n_probe` points are used), into `model`: the refined start of least stress.
pub fn embed(
    probe: ArrayView2<f64>,
    model: &Model,
    params: &GmdsParams,
) -> Result<Embedding, GmdsError> {
    let refined = embed_starts(probe, model, params)?;
    // The first of equal stresses: the better-scored start.
    refined
        .into_iter()
        .min_by(|a, b| a.stress.total_cmp(&b.stress))
        .ok_or(GmdsError::NoStart)
}

/// Every start [`embed`] refines, refined, in the order the search scored them (`start`):
/// the embedding is the one of least stress. For diagnosis (whether a start nearer the truth
/// ended at a higher stress).
pub fn embed_starts(
    probe: ArrayView2<f64>,
    model: &Model,
    params: &GmdsParams,
) -> Result<Vec<Embedding>, GmdsError> {
    params.check()?;
    let target = probe_block(probe, params)?;
    let n = params.n_probe;
    let scale = target.iter().copied().fold(0.0, f64::max);
    let weight = target.map(|&d| params.weighting.weight(d, scale));
    let fit = Fit {
        target,
        weight: weight.view(),
        cost: Cost {
            p: params.norm,
            scale,
        },
    };
    let probe_first = most_eccentric(target, |_| true);
    // The coarsest probe points: the coarse level if there is one, and at least twice as many
    // as the extremities matched. The first `n_extremities` are matched, and the first
    // `2 n_extremities` may swap places (the pairs whose exchange a single-point move cannot
    // make, at a cost quadratic in their number).
    let coarse = farthest_order(
        n,
        params.n_coarse.max(2 * params.n_extremities),
        probe_first,
        |a, b| target[[a, b]],
        |_| true,
    );
    let swappable = coarse[..coarse.len().min(2 * params.n_extremities)].to_vec();
    let model_extremities = model.extremities(params.n_model_extremities);
    // A model with fewer extremities than asked (a tiny one) matches as many as it has.
    let n_matched = params
        .n_extremities
        .min(swappable.len())
        .min(model_extremities.len());
    let probe_extremities = &swappable[..n_matched];
    let with_coarse = params.n_coarse > 0;
    // The order of sequential placement (not needed by placement from the extremities alone).
    let ranked = params.n_searched > params.n_assignments;
    let sequence = if params.placement == Placement::Extremities && !ranked {
        Vec::new()
    } else {
        farthest_order(n, n, probe_extremities[0], |a, b| target[[a, b]], |_| true)
    };
    let candidates = starts(
        model,
        fit,
        &StartSearch {
            probe: probe_extremities,
            model: &model_extremities,
            n_searched: params.n_searched.max(params.n_assignments),
            placement: params.placement,
            n_anchors: params.n_anchors,
            histogram_weight: params.histogram_weight,
            sequence: &sequence,
            n_placed: params.n_assignments,
            n_prefix: params.n_prefix,
            n_starts: if with_coarse {
                params.n_assignments
            } else {
                params.n_starts
            },
        },
    );
    let mut scratch = Scratch::default();
    let placements: Vec<Vec<SurfacePoint>> = if with_coarse {
        coarse_level(
            model,
            fit,
            params,
            &coarse,
            &swappable,
            candidates,
            &mut scratch,
        )
    } else {
        candidates
            .into_iter()
            .map(|(_, vertices)| vertices.iter().map(|&v| model.vertex_point(v)).collect())
            .collect()
    };
    let mut refined = Vec::with_capacity(placements.len());
    for (start, points) in placements.into_iter().enumerate() {
        let mut solver = Solver::new(model, fit, params.interpolation);
        for (i, &p) in points.iter().enumerate() {
            solver.add(i, p);
        }
        solver.swappable = swappable.clone();
        let (sweeps, converged) = solver.refine(params, &mut scratch, params.jumps);
        let stress = solver.total();
        refined.push(Embedding {
            distortion: solver.distortion(),
            stress,
            points: solver.points,
            iterations: sweeps,
            converged,
            start,
        });
    }
    Ok(refined)
}

/// The multiresolution start: each placement's coarse points refined alone, ranked by their
/// stress; for the best `n_starts`, every other point placed at the sample of least stress
/// against the refined coarse points. Returns one point per probe point for each.
fn coarse_level<'a>(
    model: &'a Model,
    fit: Fit<'a>,
    params: &GmdsParams,
    coarse: &[usize],
    swappable: &[usize],
    candidates: Vec<(f64, Vec<usize>)>,
    scratch: &mut Scratch,
) -> Vec<Vec<SurfacePoint>> {
    let mut refined: Vec<(f64, Vec<SurfacePoint>)> = candidates
        .into_iter()
        .map(|(_, vertices)| {
            let mut solver = Solver::new(model, fit, params.interpolation);
            for &i in coarse {
                solver.add(i, model.vertex_point(vertices[i]));
            }
            solver.swappable = swappable.to_vec();
            solver.refine(params, scratch, params.jumps);
            (solver.total(), solver.points)
        })
        .collect();
    // A stable sort: ties keep the assignment search's order.
    refined.sort_by(|a, b| a.0.total_cmp(&b.0));
    refined.truncate(params.n_starts);
    refined
        .into_iter()
        .map(|(_, points)| {
            let mut solver = Solver::new(model, fit, params.interpolation);
            for &i in coarse {
                solver.add(i, points[i]);
            }
            let n = fit.target.nrows();
            (0..n)
                .map(|i| {
                    if coarse.contains(&i) {
                        return points[i];
                    }
                    // Costs are finite (so are the model's distances): some sample is
                    // below infinity.
                    let v = solver
                        .best_vertex(i, f64::INFINITY, &mut scratch.pairs)
                        .unwrap_or(0);
                    model.vertex_point(v)
                })
                .collect()
        })
        .collect()
}

/// Refines a given embedding of the probe's first `params.n_probe` points (`start`, one point
/// each) without the search over starts: a warm start from another method's correspondence.
pub fn embed_from(
    probe: ArrayView2<f64>,
    model: &Model,
    params: &GmdsParams,
    start: &[SurfacePoint],
) -> Result<Embedding, GmdsError> {
    params.check()?;
    let target = probe_block(probe, params)?;
    let n = params.n_probe;
    if start.len() != n
        || start
            .iter()
            .any(|p| p.triangle as usize >= model.triangles().len())
    {
        return Err(GmdsError::Parameter {
            name: "start",
            value: start.len().to_string(),
            expected: "one point on the model per probe point",
        });
    }
    let scale = target.iter().copied().fold(0.0, f64::max);
    let weight = target.map(|&d| params.weighting.weight(d, scale));
    let fit = Fit {
        target,
        weight: weight.view(),
        cost: Cost {
            p: params.norm,
            scale,
        },
    };
    let mut solver = Solver::new(model, fit, params.interpolation);
    for (i, &p) in start.iter().enumerate() {
        solver.add(i, p);
    }
    let (sweeps, converged) = solver.refine(params, &mut Scratch::default(), true);
    let stress = solver.total();
    Ok(Embedding {
        distortion: solver.distortion(),
        stress,
        points: solver.points,
        iterations: sweeps,
        converged,
        start: 0,
    })
}

/// The probe's first `n_probe` rows and columns, checked.
fn probe_block<'a>(
    probe: ArrayView2<'a, f64>,
    params: &GmdsParams,
) -> Result<ArrayView2<'a, f64>, GmdsError> {
    if probe.nrows() != probe.ncols() || probe.nrows() < params.n_probe {
        return Err(GmdsError::Parameter {
            name: "n_probe",
            value: params.n_probe.to_string(),
            expected: "at most the probe's sample count",
        });
    }
    let n = params.n_probe;
    let (top, _) = probe.split_at(Axis(0), n);
    let (target, _) = top.split_at(Axis(1), n);
    crate::model::check_square(target)?;
    if target.iter().all(|&d| d == 0.0) {
        return Err(GmdsError::BadDistance {
            i: 0,
            j: 1,
            value: 0.0,
        });
    }
    Ok(target)
}

/// Halvings of a step before a point is left where it is (2⁻¹⁰ of a Newton step).
const MAX_HALVINGS: usize = 10;

/// One start's state: the probe points in play and where they are.
struct Solver<'a> {
    model: &'a Model,
    fit: Fit<'a>,
    rule: Interpolation,
    points: Vec<SurfacePoint>,
    /// The points that may swap places (the coarsest ones: extremities).
    swappable: Vec<usize>,
    active: Vec<usize>,
    /// Every point's field at every sample, `fields[v * n + j]` for point j at sample v (its
    /// interpolated distance, squared for three-point), kept current by [`Solver::set`]. A
    /// point's cost then reads three contiguous runs, one per corner of its triangle, in place
    /// of nine scattered distances per other point: the same values, so the same stresses to
    /// the bit.
    fields: Vec<f64>,
}

impl<'a> Solver<'a> {
    fn new(model: &'a Model, fit: Fit<'a>, rule: Interpolation) -> Self {
        let n = fit.target.nrows();
        Self {
            model,
            fit,
            rule,
            points: vec![
                SurfacePoint {
                    triangle: 0,
                    barycentric: [1.0 / 3.0; 3],
                };
                n
            ],
            swappable: Vec::new(),
            active: Vec::with_capacity(n),
            fields: vec![0.0; model.n_vertices() * n],
        }
    }

    /// The unweighted distortion `(mean_{i<j} |d_Y(u_i, u_j) − d_X(x_i, x_j)|^p)^(1/p)` of the
    /// points in play: eq. 12's dis φ with the sup replaced by the Lp mean.
    fn distortion(&self) -> f64 {
        let Cost { p, scale } = self.fit.cost;
        let mut sum = 0.0;
        let mut pairs = 0usize;
        for (k, &i) in self.active.iter().enumerate() {
            let at = self.points[i];
            let runs = self.runs(at);
            let edge_sq = self.model.edge_sq(at.triangle);
            for &j in &self.active[k + 1..] {
                let d = self.rule.distance(edge_sq, at.barycentric, field(&runs, j));
                sum += ((d - self.fit.target[[i, j]]) / scale).abs().powf(p);
                pairs += 1;
            }
        }
        scale * (sum / pairs.max(1) as f64).powf(1.0 / p)
    }

    fn set(&mut self, i: usize, point: SurfacePoint) {
        self.points[i] = point;
        let q = match self.rule {
            Interpolation::ThreePoint => {
                quadratic(self.model.edge_sq(point.triangle), point.barycentric)
            }
            Interpolation::Bilinear => 0.0,
        };
        let n = self.points.len();
        let b = point.barycentric;
        let columns = self
            .model
            .corners(point.triangle)
            .map(|c| self.model.distance_column(c as usize));
        let values = columns[0].iter().zip(columns[1]).zip(columns[2]);
        let slots = self.fields.iter_mut().skip(i).step_by(n);
        match self.rule {
            Interpolation::ThreePoint => {
                for (slot, ((&a, &c), &e)) in slots.zip(values) {
                    *slot = b[0] * a * a + b[1] * c * c + b[2] * e * e - q;
                }
            }
            Interpolation::Bilinear => {
                for (slot, ((&a, &c), &e)) in slots.zip(values) {
                    *slot = b[0] * a + b[1] * c + b[2] * e;
                }
            }
        }
    }

    fn add(&mut self, i: usize, point: SurfacePoint) {
        self.set(i, point);
        self.active.push(i);
    }

    /// Every point's field at the corners of `point`'s triangle: one run of `fields` each.
    fn runs(&self, point: SurfacePoint) -> [&[f64]; 3] {
        let n = self.points.len();
        self.model
            .corners(point.triangle)
            .map(|c| &self.fields[c as usize * n..][..n])
    }

    /// Point i's share of the stress if it were at `point`.
    fn point_cost(&self, i: usize, point: SurfacePoint) -> f64 {
        self.point_cost_without(i, point, i)
    }

    /// Point i's share of the stress at `point`, without its pair with `skip`.
    fn point_cost_without(&self, i: usize, point: SurfacePoint, skip: usize) -> f64 {
        let runs = self.runs(point);
        let edge_sq = self.model.edge_sq(point.triangle);
        let mut sum = 0.0;
        for &j in &self.active {
            if j != i && j != skip {
                let d = self
                    .rule
                    .distance(edge_sq, point.barycentric, field(&runs, j));
                sum += self.fit.weight[[i, j]] * self.fit.cost.of(d - self.fit.target[[i, j]]);
            }
        }
        sum
    }

    /// The sample where point i's share of the stress is least and below `bound`, the first
    /// such in sample order, among samples in a triangle; `None` if no sample is below it.
    ///
    /// A sample's sum is abandoned once it reaches the least so far: its terms are not
    /// negative, so the rest could not bring it below, and the sample found is the one the
    /// full sums give.
    fn best_vertex(
        &self,
        i: usize,
        bound: f64,
        pairs: &mut Vec<(usize, f64, f64)>,
    ) -> Option<usize> {
        let n = self.points.len();
        pairs.clear();
        pairs.extend(
            self.active
                .iter()
                .filter(|&&j| j != i)
                .map(|&j| (j, self.fit.target[[i, j]], self.fit.weight[[i, j]])),
        );
        let mut best = (bound, None);
        'samples: for (v, fields) in self.fields.chunks_exact(n).enumerate() {
            if !self.model.is_in_triangle(v) {
                continue;
            }
            let mut c = 0.0;
            for &(j, delta, w) in pairs.iter() {
                c += w * self.fit.cost.of(self.rule.at_vertex(fields[j]) - delta);
                if c >= best.0 {
                    continue 'samples;
                }
            }
            best = (c, Some(v));
        }
        best.1
    }

    /// The stress of the points in play.
    fn total(&self) -> f64 {
        0.5 * self
            .active
            .iter()
            .map(|&i| self.point_cost(i, self.points[i]))
            .sum::<f64>()
    }

    /// Moves point i to the sample of least stress if that is lower than where it is.
    fn jump(&mut self, i: usize, scratch: &mut Scratch) -> bool {
        let here = self.point_cost(i, self.points[i]);
        match self.best_vertex(i, here * (1.0 - 1e-9), &mut scratch.pairs) {
            Some(v) => {
                self.set(i, self.model.vertex_point(v));
                true
            }
            None => false,
        }
    }

    /// Exchanges the places of two points wherever that lowers the stress (their own pair's
    /// distance is unchanged by it): the move that undoes two swapped extremities, which no
    /// single-point move can.
    fn swap_sweep(&mut self) -> bool {
        let mut swapped = false;
        for x in 0..self.swappable.len() {
            for y in x + 1..self.swappable.len() {
                let (a, b) = (self.swappable[x], self.swappable[y]);
                let (pa, pb) = (self.points[a], self.points[b]);
                let now = self.point_cost_without(a, pa, b) + self.point_cost_without(b, pb, a);
                let mut after = self.point_cost_without(a, pb, b);
                if after >= now {
                    continue;
                }
                // With a in b's place, b's own terms see a there: move a first.
                self.set(a, pb);
                after += self.point_cost_without(b, pa, a);
                if after < now * (1.0 - 1e-9) {
                    self.set(b, pa);
                    swapped = true;
                } else {
                    self.set(a, pa);
                }
            }
        }
        swapped
    }

    /// Sweeps of continuous moves until the stress stops falling, then a sweep of jumps and
    /// one of swaps; again while these move points (at most five rounds). Returns the sweeps done and whether the
    /// last continuous run met the tolerance.
    fn refine(&mut self, params: &GmdsParams, scratch: &mut Scratch, jumps: bool) -> (usize, bool) {
        let mut sweeps = 0;
        let mut converged = false;
        for _round in 0..5 {
            let mut before = self.total();
            converged = false;
            for _ in 0..params.max_iterations {
                for k in 0..self.active.len() {
                    self.improve(self.active[k]);
                }
                sweeps += 1;
                let after = self.total();
                let done = before - after <= params.tolerance * before;
                before = after;
                if done {
                    converged = true;
                    break;
                }
            }
            let mut jumped = false;
            if jumps {
                for k in 0..self.active.len() {
                    jumped |= self.jump(self.active[k], scratch);
                }
            }
            jumped |= self.swap_sweep();
            if !jumped {
                break;
            }
        }
        (sweeps, converged)
    }

    /// One continuous move of point i: a Newton step, walked and halved until it lowers the
    /// point's stress (from every triangle around it if it sits on a sample).
    fn improve(&mut self, i: usize) -> bool {
        let here = self.points[i];
        let f0 = self.point_cost(i, here);
        let on_sample = here.barycentric.iter().position(|&b| b > 1.0 - 1e-9);
        let starts: Vec<SurfacePoint> = match on_sample {
            Some(k) => {
                let v = self.model.corners(here.triangle)[k] as usize;
                self.model
                    .fan(v)
                    .iter()
                    .map(|&t| self.model.corner_point(t, v))
                    .collect()
            }
            None => vec![here],
        };
        let mut steps: Vec<(SurfacePoint, [f64; 3], f64)> = starts
            .into_iter()
            .filter_map(|start| {
                self.newton_step(i, start)
                    .map(|(step, slope)| (start, step, slope))
            })
            .collect();
        if on_sample.is_some() {
            // On a sample, the step is taken in the fan triangle it points into (the
            // coordinates of the other two corners grow), where there is one.
            let inward = |(start, step, _): &(SurfacePoint, [f64; 3], f64)| {
                (0..3).all(|c| start.barycentric[c] > 0.5 || step[c] >= 0.0)
            };
            if steps.iter().any(inward) {
                steps.retain(inward);
            }
        }
        let mut best: Option<(f64, SurfacePoint)> = None;
        for (start, step, slope) in steps {
            let mut alpha = 1.0;
            for _ in 0..MAX_HALVINGS {
                let candidate = self.model.walk(start, step.map(|s| alpha * s));
                let f = self.point_cost(i, candidate);
                if f <= f0 + 1e-4 * alpha * slope && f < f0 {
                    if best.is_none_or(|b| f < b.0) {
                        best = Some((f, candidate));
                    }
                    break;
                }
                alpha *= 0.5;
            }
        }
        match best {
            Some((_, point)) => {
                self.set(i, point);
                true
            }
            None => false,
        }
    }

    /// The gradient of point i's stress at `at` in the coordinates `(β1, β2)` of a step
    /// `β1 (v1 − v0) + β2 (v2 − v0)`, and two parts of its Hessian: Gauss–Newton and the
    /// curvature of the distances where it majorises (both `[h11, h12, h22]`).
    fn derivatives(&self, i: usize, at: SurfacePoint) -> ([f64; 2], [f64; 3], [f64; 3]) {
        let edge_sq = self.model.edge_sq(at.triangle);
        let gram = self.model.gram(at.triangle);
        let b = at.barycentric;
        let runs = self.runs(at);
        let dq = quadratic_gradient(edge_sq, b);
        let q = quadratic(edge_sq, b);
        let Cost { p, scale } = self.fit.cost;
        let tiny = 1e-12 * scale;
        let mut g = [0.0; 2];
        let mut gauss_newton = [0.0; 3];
        let mut curvature = [0.0; 3];
        for &j in &self.active {
            if j == i {
                continue;
            }
            let f = field(&runs, j);
            let (d, grad) = match self.rule {
                Interpolation::ThreePoint => {
                    let d2 = b[0] * f[0] + b[1] * f[1] + b[2] * f[2] - q;
                    let d = d2.max(0.0).sqrt();
                    if d <= tiny {
                        continue;
                    }
                    let gb = [f[0] - dq[0], f[1] - dq[1], f[2] - dq[2]];
                    let s = 0.5 / d;
                    (d, [(gb[1] - gb[0]) * s, (gb[2] - gb[0]) * s])
                }
                Interpolation::Bilinear => (
                    b[0] * f[0] + b[1] * f[1] + b[2] * f[2],
                    [f[1] - f[0], f[2] - f[0]],
                ),
            };
            let r = d - self.fit.target[[i, j]];
            let w = self.fit.weight[[i, j]]
                * if p == 2.0 {
                    1.0
                } else {
                    0.5 * p * (r / scale).abs().powf(p - 2.0)
                };
            g[0] += 2.0 * w * r * grad[0];
            g[1] += 2.0 * w * r * grad[1];
            let wg = 2.0 * w * (p - 1.0);
            gauss_newton[0] += wg * grad[0] * grad[0];
            gauss_newton[1] += wg * grad[0] * grad[1];
            gauss_newton[2] += wg * grad[1] * grad[1];
            if self.rule == Interpolation::ThreePoint && r > 0.0 {
                // The curvature of d, (G − ∇d ∇dᵀ) / d, where it majorises.
                let c = 2.0 * w * r / d;
                curvature[0] += c * (gram[0] - grad[0] * grad[0]);
                curvature[1] += c * (gram[1] - grad[0] * grad[1]);
                curvature[2] += c * (gram[2] - grad[1] * grad[1]);
            }
        }
        (g, gauss_newton, curvature)
    }

    /// The Newton step of point i's stress at `at`, as a barycentric step, and the directional
    /// derivative along it (negative); `None` where the gradient vanishes.
    fn newton_step(&self, i: usize, at: SurfacePoint) -> Option<([f64; 3], f64)> {
        let gram = self.model.gram(at.triangle);
        let (g, gauss_newton, curvature) = self.derivatives(i, at);
        if g[0] == 0.0 && g[1] == 0.0 {
            return None;
        }
        let gram_trace = gram[0] + gram[2];
        let solve = |h: [f64; 3]| -> Option<[f64; 2]> {
            let trace = h[0] + h[2];
            let eps = 1e-9 * trace / gram_trace.max(f64::MIN_POSITIVE) + f64::MIN_POSITIVE;
            let h = [
                h[0] + eps * gram[0],
                h[1] + eps * gram[1],
                h[2] + eps * gram[2],
            ];
            let det = h[0] * h[2] - h[1] * h[1];
            (det > 0.0 && h[0] > 0.0).then(|| {
                [
                    -(h[2] * g[0] - h[1] * g[1]) / det,
                    -(-h[1] * g[0] + h[0] * g[1]) / det,
                ]
            })
        };
        let full = [
            gauss_newton[0] + curvature[0],
            gauss_newton[1] + curvature[1],
            gauss_newton[2] + curvature[2],
        ];
        let beta = solve(full).or_else(|| solve(gauss_newton))?;
        let slope = g[0] * beta[0] + g[1] * beta[1];
        if slope.is_nan() || slope >= 0.0 || !beta.iter().all(|x| x.is_finite()) {
            return None;
        }
        Some(([-beta[0] - beta[1], beta[0], beta[1]], slope))
    }
}

/// Point j's field at the three corners whose runs of [`Solver::fields`] are `runs`.
#[inline]
fn field(runs: &[&[f64]; 3], j: usize) -> [f64; 3] {
    runs.map(|run| run[j])
}

/// Buffers reused by the sweeps over all samples.
#[derive(Default)]
struct Scratch {
    /// Another point, its probe distance and its weight, for each pair of a point.
    pairs: Vec<(usize, f64, f64)>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh::SplitMix64;
    use ndarray::Array2;

    /// A bumpy surface over a grid with its straight-line distances (any metric will do for
    /// derivatives), and a probe of perturbed distances.
    fn instance(seed: u64) -> (Model, Array2<f64>) {
        let mut rng = SplitMix64::new(seed);
        let model = crate::model::bumpy_grid(7, &mut rng);
        let d = model.distances();
        let n = 12;
        let mut target = Array2::zeros((n, n));
        for i in 0..n {
            for j in i + 1..n {
                let v = d[[3 * i, 3 * j + 1]] * (0.8 + 0.4 * rng.next_f64()) + 0.1;
                target[[i, j]] = v;
                target[[j, i]] = v;
            }
        }
        (model, target)
    }

    #[test]
    fn gradients_agree_with_finite_differences() {
        for (rule, weighting, p) in [
            (Interpolation::ThreePoint, Weighting::Uniform, 2.0),
            (Interpolation::ThreePoint, Weighting::Sammon, 2.0),
            (Interpolation::ThreePoint, Weighting::Elastic, 2.0),
            (Interpolation::ThreePoint, Weighting::Uniform, 6.0),
            (Interpolation::Bilinear, Weighting::Sammon, 2.0),
            (Interpolation::Bilinear, Weighting::Uniform, 4.0),
        ] {
            let (model, target) = instance(11);
            let scale = target.iter().copied().fold(0.0, f64::max);
            let weight = target.map(|&d| weighting.weight(d, scale));
            let fit = Fit {
                target: target.view(),
                weight: weight.view(),
                cost: Cost { p, scale },
            };
            let mut solver = Solver::new(&model, fit, rule);
            let mut rng = SplitMix64::new(5);
            for i in 0..target.nrows() {
                let (a, b) = (0.1 + 0.35 * rng.next_f64(), 0.1 + 0.35 * rng.next_f64());
                let t = rng.below(model.triangles().len()) as u32;
                solver.add(
                    i,
                    SurfacePoint {
                        triangle: t,
                        barycentric: [1.0 - a - b, a, b],
                    },
                );
            }
            for i in 0..target.nrows() {
                let at = solver.points[i];
                let (g, _, _) = solver.derivatives(i, at);
                let h = 1e-6;
                for (k, dir) in [[-1.0, 1.0, 0.0], [-1.0, 0.0, 1.0]].iter().enumerate() {
                    let moved = |s: f64| SurfacePoint {
                        triangle: at.triangle,
                        barycentric: [0, 1, 2].map(|c| at.barycentric[c] + s * dir[c]),
                    };
                    let fd = (solver.point_cost(i, moved(h)) - solver.point_cost(i, moved(-h)))
                        / (2.0 * h);
                    let tolerance = 1e-5 * (1.0 + fd.abs().max(g[k].abs()));
                    assert!(
                        (fd - g[k]).abs() < tolerance,
                        "{rule:?} {weighting:?} p={p}: point {i}, coordinate {k}: gradient {} vs finite difference {fd}",
                        g[k]
                    );
                }
            }
        }
    }

    /// A search sized for [`instance`]'s 12 probe points, refining `n_starts` starts.
    fn small_search(target: &Array2<f64>, n_starts: usize) -> GmdsParams {
        GmdsParams {
            n_probe: target.nrows(),
            n_extremities: 4,
            n_model_extremities: 8,
            n_assignments: 8,
            n_starts,
            ..GmdsParams::default()
        }
    }

    #[test]
    fn refinement_never_raises_the_stress() {
        let (model, target) = instance(2);
        let params = small_search(&target, 2);
        let scale = target.iter().copied().fold(0.0, f64::max);
        let weight = target.map(|&d| params.weighting.weight(d, scale));
        let fit = Fit {
            target: target.view(),
            weight: weight.view(),
            cost: Cost { p: 2.0, scale },
        };
        let mut solver = Solver::new(&model, fit, params.interpolation);
        for i in 0..target.nrows() {
            solver.add(i, model.vertex_point(i));
        }
        let mut before = solver.total();
        for _ in 0..20 {
            for k in 0..solver.active.len() {
                solver.improve(solver.active[k]);
                let now = solver.total();
                assert!(now <= before * (1.0 + 1e-12), "{now} > {before}");
                before = now;
            }
        }
        // The embedding's stress and distortion are what its points give, recomputed here
        // pair by pair from the model's distances.
        let embedding = embed(target.view(), &model, &params).unwrap();
        let n = target.nrows();
        let (mut stress, mut sum, mut pairs) = (0.0, 0.0, 0.0);
        for i in 0..n {
            for j in i + 1..n {
                let (u, v) = (embedding.points[i], embedding.points[j]);
                let r = model.distance(u, v, params.interpolation) - target[[i, j]];
                stress += weight[[i, j]] * r * r;
                sum += r * r;
                pairs += 1.0;
            }
        }
        let distortion = (sum / pairs).sqrt();
        assert!(
            (embedding.stress - stress).abs() <= 1e-9 * stress,
            "stress {} against {stress} recomputed",
            embedding.stress
        );
        assert!(
            (embedding.distortion - distortion).abs() <= 1e-9 * distortion,
            "distortion {} against {distortion} recomputed",
            embedding.distortion
        );
    }

    #[test]
    fn the_embedding_is_the_refined_start_of_least_stress() {
        let (model, target) = instance(3);
        let params = small_search(&target, 4);
        // Here the least stress is not the first start's (the third's, at this seed).
        let starts = embed_starts(target.view(), &model, &params).unwrap();
        assert!(!starts.is_empty() && starts.len() <= params.n_starts);
        for (k, start) in starts.iter().enumerate() {
            assert_eq!(start.start, k);
        }
        // Not the first start: the search's order is not the refined stresses' order, so a
        // choice of the first would differ.
        let least = starts
            .iter()
            .min_by(|a, b| a.stress.total_cmp(&b.stress))
            .unwrap();
        assert_ne!(
            least.start, 0,
            "this seed's least stress is a later start's"
        );
        assert_eq!(
            embed(target.view(), &model, &params).unwrap().start,
            least.start
        );
    }

    /// A probe that is a set of the model's own samples embeds back with little distortion:
    /// the planted answer (of none, or an isometric copy of it) is found to within 1% of the
    /// diameter (0.37% here; the refinement stops at its relative tolerance).
    #[test]
    fn a_probe_of_model_samples_embeds_without_distortion() {
        let model = crate::model::tests::flat(7);
        let planted: Vec<usize> = (0..12).map(|i| (5 * i + 2) % model.n_vertices()).collect();
        let d = model.distances();
        let target = Array2::from_shape_fn((12, 12), |(i, j)| d[[planted[i], planted[j]]]);
        // A search wider than `small_search`'s, which on this symmetric grid ends 6% of the
        // diameter away (0.49).
        let params = GmdsParams {
            n_model_extremities: 16,
            n_assignments: 32,
            n_starts: 8,
            ..small_search(&target, 4)
        };
        // Started away from the answer: the search's starts place the points anew.
        let embedding = embed(target.view(), &model, &params).unwrap();
        assert!(
            embedding.distortion < 0.01 * model.diameter(),
            "distortion {} of a diameter {}",
            embedding.distortion,
            model.diameter()
        );
    }

    #[test]
    fn parameters_out_of_range_are_named() {
        let d = GmdsParams::default();
        for (bad, named) in [
            (GmdsParams { n_starts: 0, ..d }, "n_starts = 0"),
            (GmdsParams { norm: 1.0, ..d }, "norm = 1"),
            (GmdsParams { n_coarse: 8, ..d }, "n_coarse = 8"),
            (
                GmdsParams {
                    n_searched: 16,
                    ..d
                },
                "n_searched = 16",
            ),
            (GmdsParams { n_prefix: 6, ..d }, "n_prefix = 6"),
            (
                GmdsParams {
                    histogram_weight: -1.0,
                    ..d
                },
                "histogram_weight = -1",
            ),
            // Weights and sizes that pass as numbers but make every cost infinite or the
            // search endless.
            (
                GmdsParams {
                    histogram_weight: 1e308,
                    ..d
                },
                "histogram_weight = 1000000000",
            ),
            (
                GmdsParams {
                    n_extremities: 10,
                    n_model_extremities: 40,
                    ..d
                },
                "n_extremities = 10 (with n_model_extremities = 40",
            ),
            (
                GmdsParams {
                    n_assignments: 5000,
                    n_starts: 4,
                    ..d
                },
                "n_assignments = 5000",
            ),
            (
                GmdsParams {
                    n_searched: 10_000,
                    ..d
                },
                "n_searched = 10000",
            ),
            (
                GmdsParams {
                    max_iterations: 1 << 20,
                    ..d
                },
                "max_iterations = 1048576",
            ),
        ] {
            let message = bad.check().unwrap_err().to_string();
            assert!(message.contains(named), "{message}");
        }
    }
}
