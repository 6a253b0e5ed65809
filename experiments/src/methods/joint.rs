//! `kind = "joint"`: the paper's joint intrinsic–extrinsic distance (sections 3–4): each
//! shape's probe (its first `n_probe` farthest-point samples, with its own sample mesh's edges)
//! deformed to fit the other shape's sample mesh of `n_samples` points, over a sweep of λ; the
//! frontier is the pair's record and a scalarisation of it the distance. Asymmetric: d(i, j)
//! fits shape i to shape j.
//!
//! Starts (`init`): `"identity"` (Z = X, the paper's simplest), or the name of an ICP method of
//! the config (Z = X after the rigid motion ICP found for the pair) or of a GMDS method (Z =
//! the points of the model that GMDS embedded the probe at). Several starts are all swept; at
//! each λ the one of least cost wins. In a run each start is a method of its own (`MultiStart`),
//! so its records are cached apart from the others'.

use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};

use super::gmds::GmdsRecord;
use super::icp::IcpRecord;
use super::sampling::{Sampling, cached_sampled_surface};
use super::{
    Computed, Configured, Frontiers, Inputs, Method, Morph, Need, Registration, entry_table,
    parse_entry,
};
use crate::codec::{Decoder, Encoder};
use crate::dataset::Shape;
use crate::pairwise::{PairRecords, Record};
use crate::store::Cache;

pub const REGISTRATION: Registration = Registration {
    kind: "joint",
    parse,
};

/// The start that needs no other method.
const IDENTITY: &str = "identity";

/// The entry's keys.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Keys {
    /// Probe points per shape (the paper: 100).
    #[serde(skip_serializing_if = "Option::is_none")]
    n_probe: Option<usize>,
    /// Points of a coarse level fitted first at each λ (0: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    n_coarse: Option<usize>,
    /// D_X̂: `"graph"` (Dijkstra on the probe's edges) or `"fast-marching"` (on the surface).
    #[serde(skip_serializing_if = "Option::is_none")]
    reference: Option<ReferenceKind>,
    /// The sweep (each ≥ 0; swept in the order given).
    #[serde(skip_serializing_if = "Option::is_none")]
    lambdas: Option<Vec<f64>>,
    /// `"lambda-norm"`, `"area"`, `"equal"`, `"fixed-intrinsic"` or `"utopia"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    scalarization: Option<ScalarizationKind>,
    /// λ of `lambda-norm`.
    #[serde(skip_serializing_if = "Option::is_none")]
    scalar_lambda: Option<f64>,
    /// ε of `fixed-intrinsic` (relative squared stretch).
    #[serde(skip_serializing_if = "Option::is_none")]
    epsilon: Option<f64>,
    /// What divides the terms: `"pair"` (the probe's and the model's diameters) or `"probe"`
    /// (the probe's squared diameter).
    #[serde(skip_serializing_if = "Option::is_none")]
    normalize: Option<Normalization>,
    /// `"min"`, `"mean"` or `"max"` of d(i, j) and d(j, i).
    #[serde(skip_serializing_if = "Option::is_none")]
    symmetrize: Option<eval::Symmetrization>,
    /// Starts: `"identity"` or names of ICP and GMDS methods of this config.
    #[serde(skip_serializing_if = "Option::is_none")]
    init: Option<Vec<String>>,
    /// y*: `"facing"` (the exact closest point among the triangles facing the way the probe
    /// does), `"surface"` (the exact closest point) or `"inverse-distance"` (the paper's rule).
    #[serde(skip_serializing_if = "Option::is_none")]
    closest: Option<ClosestKind>,
    /// d_ext: `"one-sided"` (probe to model, eq. 19) or `"two-sided"` (and model to probe).
    #[serde(skip_serializing_if = "Option::is_none")]
    extrinsic: Option<joint::ExtrinsicTerm>,
    /// With `"two-sided"`: the model's first samples measured against the probe.
    #[serde(skip_serializing_if = "Option::is_none")]
    coverage_points: Option<usize>,
    /// The inner problem's misfit: `"plane"` (point-to-plane) or `"point"` (eq. 29).
    #[serde(skip_serializing_if = "Option::is_none")]
    misfit: Option<joint::Misfit>,
    /// Nearest model points averaged by `inverse-distance`.
    #[serde(skip_serializing_if = "Option::is_none")]
    closest_k: Option<usize>,
    /// `"global"` (eq. 24) or `"local"` (eq. 20).
    #[serde(skip_serializing_if = "Option::is_none")]
    intrinsic: Option<joint::IntrinsicTerm>,
    /// `"conjugate-gradient"` or `"lbfgs"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    solver: Option<joint::Solver>,
    /// Most outer iterations per λ.
    #[serde(skip_serializing_if = "Option::is_none")]
    max_outer: Option<usize>,
    /// Most solver iterations per outer iteration.
    #[serde(skip_serializing_if = "Option::is_none")]
    max_inner: Option<usize>,
    /// RMS change of Z (share of the probe's diameter) below which a fit has converged.
    #[serde(skip_serializing_if = "Option::is_none")]
    tolerance: Option<f64>,
    /// Accept only steps that lower the true cost.
    #[serde(skip_serializing_if = "Option::is_none")]
    safeguard: Option<bool>,
}

/// Where D_X̂ comes from (the runner's choice: the library takes the matrix or the graph).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum ReferenceKind {
    Graph,
    FastMarching,
}

/// The name of a `joint::Scalarization`, whose parameter is a key of its own in the config
/// (`scalar_lambda`, `epsilon`), so that the entry stays a flat table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum ScalarizationKind {
    LambdaNorm,
    Area,
    Equal,
    FixedIntrinsic,
    Utopia,
}

/// What makes a pair's terms dimensionless (both are squared lengths).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum Normalization {
    /// The probe's squared diameter (`joint::Frontier::scale`): d(i, j) in shape i's units,
    /// as frontiers are reported.
    Probe,
    /// The product of the probe's and the model's diameters (each its own probe's geodesic
    /// diameter): the same divisor for d(i, j) and d(j, i), so a symmetrisation compares two
    /// numbers in one unit (the default). Divided by the probe's alone, the larger shape's
    /// direction is divided by the larger number, and `min` favours it whatever its fit.
    Pair,
}

/// The name of a `joint::ClosestPoint` (its `k` is the key `closest_k`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum ClosestKind {
    Surface,
    InverseDistance,
    Facing,
}

/// The λ of the default `lambda-norm`: both terms are mean squared lengths, so λ = 1 weighs a
/// unit of stretch as a unit of misfit.
pub(crate) const SCALAR_LAMBDA: f64 = 1.0;
/// The default ε of `fixed-intrinsic`: a relative squared stretch of 10⁻⁵ (an RMS change of
/// the probe's geodesics of 0.3% of its diameter), inside the frontiers of same-class TOSCA
/// pairs, whose d_int runs from 10⁻⁶ to 10⁻⁴ over the default sweep (`cargo bench -p joint`).
pub(crate) const EPSILON: f64 = 1e-5;
/// The inverse-distance rule's default k: the three corners of a triangle around a point.
const CLOSEST_K: usize = 3;

/// A configured joint method.
#[derive(Clone)]
pub struct Joint {
    name: String,
    sampling: geodesic::FarthestPointParams,
    n_probe: usize,
    n_coarse: usize,
    reference: ReferenceKind,
    lambdas: Vec<f64>,
    scalarization: joint::Scalarization,
    normalize: Normalization,
    symmetrize: eval::Symmetrization,
    init: Vec<String>,
    params: joint::JointParams,
}

fn parse(name: &str, keys: &toml::Table, _seed: u64) -> Result<Box<dyn Configured>> {
    let joint = parse_joint(name, keys)?;
    Ok(if joint.init.len() > 1 {
        Box::new(MultiStart::new(joint))
    } else {
        Box::new(joint)
    })
}

/// The method of an entry's keys, with every start in `init`.
fn parse_joint(name: &str, keys: &toml::Table) -> Result<Joint> {
    // `sampling = "sample-mesh"` only; `geodesic` also measures `reference = "fast-marching"`.
    let (sampling, keys): (_, Keys) = parse_entry(keys, &[])?;
    let sampling = sampling.sample_mesh(geodesic::FarthestPointParams::default().n_samples)?;
    let n_probe = keys.n_probe.unwrap_or(100);
    if n_probe < 4 || n_probe > sampling.n_samples {
        bail!(
            "n_probe = {n_probe}: the probe needs at least 4 points and at most n_samples = {} (it is the first n_probe of the model's samples)",
            sampling.n_samples
        );
    }
    let n_coarse = keys.n_coarse.unwrap_or(0);
    if n_coarse != 0 && !(4..n_probe).contains(&n_coarse) {
        bail!(
            "n_coarse = {n_coarse}: 0 (no coarse level) or from 4 to fewer than n_probe = {n_probe}"
        );
    }
    let lambdas = keys.lambdas.unwrap_or_else(joint::default_lambdas);
    if lambdas.is_empty() {
        bail!("lambdas = []: give at least one λ");
    }
    if let Some(l) = lambdas.iter().find(|l| !(l.is_finite() && **l >= 0.0)) {
        bail!("lambdas: {l} is not a finite λ ≥ 0");
    }
    let scalar_lambda = keys.scalar_lambda.unwrap_or(SCALAR_LAMBDA);
    let epsilon = keys.epsilon.unwrap_or(EPSILON);
    let kind = keys.scalarization.unwrap_or(ScalarizationKind::LambdaNorm);
    if keys.scalar_lambda.is_some() && kind != ScalarizationKind::LambdaNorm {
        bail!("scalar_lambda applies only with scalarization = \"lambda-norm\"");
    }
    if keys.epsilon.is_some() && kind != ScalarizationKind::FixedIntrinsic {
        bail!("epsilon applies only with scalarization = \"fixed-intrinsic\"");
    }
    if !(scalar_lambda.is_finite() && scalar_lambda >= 0.0) {
        bail!("scalar_lambda = {scalar_lambda}: a finite λ ≥ 0");
    }
    if !(epsilon.is_finite() && epsilon >= 0.0) {
        bail!("epsilon = {epsilon}: a finite number ≥ 0");
    }
    // The λ-norm is the least d_int + λ d_ext over the frontier's points: at a λ that was not
    // fitted it reads points fitted at other λ, an upper bound that looks like a distance.
    if kind == ScalarizationKind::LambdaNorm && !is_swept(&lambdas, scalar_lambda) {
        bail!(
            "scalar_lambda = {scalar_lambda}{} is not one of lambdas = {lambdas:?}: the λ-norm would read points fitted at other λ (an upper bound); add it to lambdas or choose one of them",
            if keys.scalar_lambda.is_none() {
                " (the default)"
            } else {
                ""
            }
        );
    }
    let scalarization = match kind {
        ScalarizationKind::LambdaNorm => joint::Scalarization::LambdaNorm(scalar_lambda),
        ScalarizationKind::Area => joint::Scalarization::Area,
        ScalarizationKind::Equal => joint::Scalarization::Equal,
        ScalarizationKind::FixedIntrinsic => joint::Scalarization::FixedIntrinsic(epsilon),
        ScalarizationKind::Utopia => joint::Scalarization::Utopia,
    };
    let init = keys.init.unwrap_or_else(|| vec![IDENTITY.to_string()]);
    if init.is_empty() {
        bail!("init = []: give at least one start (\"identity\" or a method's name)");
    }
    let mut sorted = init.clone();
    sorted.sort();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        bail!("init names \"{}\" twice", w[0]);
    }
    let closest_kind = keys.closest.unwrap_or(ClosestKind::Facing);
    if keys.closest_k.is_some() && closest_kind != ClosestKind::InverseDistance {
        bail!("closest_k applies only with closest = \"inverse-distance\"");
    }
    let d = joint::JointParams::default();
    let extrinsic = keys.extrinsic.unwrap_or(d.extrinsic);
    // The model at the probe's resolution: its first n_probe samples are a farthest-point
    // sampling as the probe is, so both halves of the two-sided term weigh equal shares of
    // area, and the half costs as many closest-point queries as the other.
    let coverage_points = match (extrinsic, keys.coverage_points) {
        (joint::ExtrinsicTerm::OneSided, Some(_)) => {
            bail!("coverage_points applies only with extrinsic = \"two-sided\"")
        }
        (joint::ExtrinsicTerm::OneSided, None) => None,
        (joint::ExtrinsicTerm::TwoSided, given) => {
            let k = given.unwrap_or(n_probe);
            if k == 0 || k > sampling.n_samples {
                bail!(
                    "coverage_points = {k}: from 1 to n_samples = {} (the model's first samples)",
                    sampling.n_samples
                );
            }
            Some(k)
        }
    };
    let params = joint::JointParams {
        intrinsic: keys.intrinsic.unwrap_or(d.intrinsic),
        extrinsic,
        coverage_points,
        closest: match closest_kind {
            ClosestKind::Surface => joint::ClosestPoint::Surface,
            ClosestKind::InverseDistance => joint::ClosestPoint::InverseDistance {
                k: keys.closest_k.unwrap_or(CLOSEST_K),
            },
            ClosestKind::Facing => joint::ClosestPoint::Facing,
        },
        misfit: keys.misfit.unwrap_or(d.misfit),
        solver: keys.solver.unwrap_or(d.solver),
        max_outer: keys.max_outer.unwrap_or(d.max_outer),
        max_inner: keys.max_inner.unwrap_or(d.max_inner),
        tolerance: keys.tolerance.unwrap_or(d.tolerance),
        safeguard: keys.safeguard.unwrap_or(d.safeguard),
    };
    params.check()?;
    Ok(Joint {
        name: name.to_string(),
        sampling,
        n_probe,
        n_coarse,
        reference: keys.reference.unwrap_or(ReferenceKind::Graph),
        lambdas,
        scalarization,
        // The pair's diameters: `min` below compares d(i, j) with d(j, i), which it can do
        // only if both are in one unit. Divided by the probe's diameter alone, the larger
        // shape's direction is divided by the larger number and wins whatever its fit.
        normalize: keys.normalize.unwrap_or(Normalization::Pair),
        // The smaller of the two directions: a welded probe cannot open its weld to fit the
        // unwelded model, while the unwelded probe fits the welded model (the glove fits the
        // hand with glued fingers, section 3), so one direction survives topological noise.
        // That holds when each direction measures how well one shape becomes the other (the
        // two-sided extrinsic term, `joint::ExtrinsicTerm`) in the pair's unit (above): with
        // a one-sided term, `min` picks the direction whose probe lies on part of its model.
        symmetrize: keys.symmetrize.unwrap_or(eval::Symmetrization::Min),
        init,
        params,
    })
}

/// Whether `lambda` is one of `lambdas`: a λ written in decimal is one of the sweep's when it
/// is that value to rounding (the default sweep's 10^(k/3) are computed).
pub(crate) fn is_swept(lambdas: &[f64], lambda: f64) -> bool {
    lambdas
        .iter()
        .any(|&l| (l - lambda).abs() <= 1e-9 * l.abs().max(lambda.abs()))
}

/// A joint method of several starts, run as one single-start method per start. The sweep from
/// one start does not depend on the others (`joint::frontier`), so each start is cached on its
/// own: a start added to a config computes that start only, reusing the records of a config
/// that had the others. At each λ the start of least cost wins, as in `joint::frontier`.
struct MultiStart {
    /// Every start: the keys, the distance and `tisim pareto` (which sweeps them together).
    joint: Joint,
    /// One method per start, named `NAME[START]` (in progress and checkpoints).
    starts: Vec<Joint>,
}

impl MultiStart {
    fn new(joint: Joint) -> Self {
        let starts = joint
            .init
            .iter()
            .map(|start| Joint {
                name: format!("{}[{start}]", joint.name),
                init: vec![start.clone()],
                ..joint.clone()
            })
            .collect();
        Self { joint, starts }
    }
}

impl Configured for MultiStart {
    fn name(&self) -> &str {
        Method::name(&self.joint)
    }
    fn kind(&self) -> &'static str {
        Method::kind(&self.joint)
    }
    fn resolved(&self) -> toml::Table {
        Method::resolved(&self.joint)
    }
    fn compare_key(&self) -> String {
        Configured::compare_key(&self.joint)
    }
    fn is_symmetric(&self) -> bool {
        Method::is_symmetric(&self.joint)
    }
    fn symmetrization(&self) -> eval::Symmetrization {
        Method::symmetrization(&self.joint)
    }
    fn needs(&self) -> Vec<Need> {
        Method::needs(&self.joint)
    }
    fn check_need(&self, need: &Need, kind: &str, theirs: &toml::Table) -> Result<()> {
        Method::check_need(&self.joint, need, kind, theirs)
    }
    fn compute(&self, context: &super::RunContext, inputs: &Inputs) -> Result<Computed> {
        let parts = self
            .starts
            .iter()
            .map(|start| super::compute(start, context, inputs))
            .collect::<Result<Vec<_>>>()?;
        let records = parts
            .iter()
            .map(|part| {
                part.records_of::<JointRecord>()
                    .ok_or_else(|| anyhow!("a start of {} kept no joint records", self.name()))
            })
            .collect::<Result<Vec<_>>>()?;
        let merged = PairRecords::merged(&records, best_start)
            .ok_or_else(|| anyhow!("the starts of {} cover different shapes", self.name()))?;
        Ok(Computed::of_parts(&parts, merged, |r| {
            self.joint.distance(r)
        }))
    }
    fn frontiers(&self) -> Option<&dyn Frontiers> {
        Some(&self.joint)
    }
    fn description(
        &self,
        shape: &Shape,
        cache: &Cache,
    ) -> Result<Box<dyn std::any::Any + Send + Sync>> {
        Configured::description(&self.joint, shape, cache)
    }
}

/// A pair's frontier over several starts from each start's own (in `init` order): at each λ the
/// point of least d_int + λ d_ext, the earlier start on a tie, as `joint::frontier` chooses
/// when it sweeps them together (it compares the terms before normalising; the order is the
/// same up to rounding).
fn best_start(records: &[&JointRecord]) -> JointRecord {
    let cost = |p: &JointPoint| p.intrinsic + p.lambda * p.extrinsic;
    let mut best = records[0].clone();
    for (s, record) in records.iter().enumerate().skip(1) {
        for (point, candidate) in best.points.iter_mut().zip(&record.points) {
            if cost(candidate) < cost(point) {
                *point = JointPoint {
                    start: s,
                    ..candidate.clone()
                };
            }
        }
    }
    best
}

/// One λ of a pair's frontier.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPoint {
    /// λ.
    pub lambda: f64,
    /// d_int / scale.
    pub intrinsic: f64,
    /// d_ext / scale.
    pub extrinsic: f64,
    /// Index into `init` of the winning start.
    pub start: usize,
    /// Outer iterations of the winning fit.
    pub outer_iterations: usize,
    /// Whether it converged.
    pub converged: bool,
}

/// What the joint distance keeps of a pair (probe i, model j): the frontier. The distance is
/// the method's scalarisation of it, applied when the matrix is made, so methods that differ
/// only in `scalarization` share the records.
#[derive(Debug, Clone, PartialEq)]
pub struct JointRecord {
    /// The probe's squared diameter (mesh units squared) that normalises the terms.
    pub scale: f64,
    /// The model's squared diameter (its own probe's, as `scale` is the probe's).
    pub model_scale: f64,
    /// One point per λ, in sweep order.
    pub points: Vec<JointPoint>,
}

impl JointRecord {
    /// `(d_int, d_ext)` of every λ divided by the probe's squared diameter.
    pub fn frontier(&self) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .map(|p| (p.intrinsic, p.extrinsic))
            .collect()
    }

    /// The record of a frontier whose model is `model`.
    fn of(frontier: &joint::Frontier, model: &JointShape) -> Self {
        let normalized = frontier.normalized();
        let model_diameter = model.probe.diameter();
        JointRecord {
            scale: frontier.scale,
            // As `joint::Frontier::scale` is made of the probe's.
            model_scale: if model_diameter > 0.0 {
                model_diameter * model_diameter
            } else {
                1.0
            },
            points: frontier
                .points
                .iter()
                .zip(normalized)
                .map(|(p, (intrinsic, extrinsic))| JointPoint {
                    lambda: p.lambda,
                    intrinsic,
                    extrinsic,
                    start: p.start,
                    outer_iterations: p.outer_iterations,
                    converged: p.converged,
                })
                .collect(),
        }
    }

    /// `(d_int, d_ext)` of every λ divided as `normalize` says.
    pub(crate) fn normalized_frontier(&self, normalize: Normalization) -> Vec<(f64, f64)> {
        match normalize {
            Normalization::Probe => self.frontier(),
            Normalization::Pair => {
                // scale / sqrt(scale · model_scale): the probe's diameter over the model's.
                let factor = (self.scale / self.model_scale).sqrt();
                self.points
                    .iter()
                    .map(|p| (p.intrinsic * factor, p.extrinsic * factor))
                    .collect()
            }
        }
    }
}

impl Record for JointRecord {
    /// The default scalarisation (the λ-norm at λ = 1); `Joint::distance` applies the
    /// configured one.
    fn distance(&self) -> f64 {
        joint::Scalarization::LambdaNorm(SCALAR_LAMBDA).of_points(&self.frontier())
    }
    fn converged(&self) -> bool {
        self.points.iter().all(|p| p.converged)
    }
    fn encode(&self, out: &mut Encoder) {
        out.f64(self.scale)
            .f64(self.model_scale)
            .usize(self.points.len());
        for p in &self.points {
            out.f64(p.lambda)
                .f64(p.intrinsic)
                .f64(p.extrinsic)
                .usize(p.start)
                .usize(p.outer_iterations)
                .bool(p.converged);
        }
    }
    fn decode(input: &mut Decoder) -> Option<Self> {
        let scale = input.f64()?;
        let model_scale = input.f64()?;
        let n = input.usize()?;
        if n == 0 || n > 1 << 16 {
            return None;
        }
        let points = (0..n)
            .map(|_| {
                Some(JointPoint {
                    lambda: input.f64()?,
                    intrinsic: input.f64()?,
                    extrinsic: input.f64()?,
                    start: input.usize()?,
                    outer_iterations: input.usize()?,
                    converged: input.bool()?,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Self {
            scale,
            model_scale,
            points,
        })
    }
    /// The joint distance is directed (a frontier per ordered pair), so its records are never
    /// turned round.
    fn reversed(&self) -> Self {
        self.clone()
    }
}

/// A shape as the joint distance sees it: its probe and its model surface.
pub struct JointShape {
    probe: joint::Probe,
    /// The coarse level's edges (empty without one) and the level.
    coarse_edges: Vec<[u32; 2]>,
    levels: Option<joint::Multiresolution>,
    model: joint::Model,
    /// The probe's reference distances, when they come from the surface.
    given_reference: Option<ndarray::Array2<f64>>,
}

impl Frontiers for Joint {
    fn frontiers(
        &self,
        context: &super::RunContext,
        inputs: &Inputs,
        pairs: &[(usize, usize)],
    ) -> Result<Vec<Morph>> {
        let shapes = super::describe_all(self, context)?;
        pairs
            .iter()
            .map(|&(i, j)| {
                let (probe, model) = (&shapes[i], &shapes[j]);
                let starts = self.starts(probe, model, (i, j), inputs)?;
                let frontier = self.sweep(probe, model, &starts)?;
                Ok(Morph {
                    value: Method::distance(self, &JointRecord::of(&frontier, model)),
                    frontier,
                    probe_triangles: probe.probe.triangles().to_vec(),
                    model_points: model.model.points().to_vec(),
                    model_triangles: model.model.triangles().to_vec(),
                })
            })
            .collect()
    }
}

impl Joint {
    fn sweep(
        &self,
        probe: &JointShape,
        model: &JointShape,
        starts: &[Vec<[f64; 3]>],
    ) -> Result<joint::Frontier> {
        Ok(match &probe.levels {
            Some(levels) => joint::frontier_multiresolution(
                &probe.probe,
                levels,
                &model.model,
                starts,
                &self.lambdas,
                &self.params,
            )?,
            None => joint::frontier(
                &probe.probe,
                &model.model,
                starts,
                &self.lambdas,
                &self.params,
            )?,
        })
    }

    fn probe_sampling(&self) -> geodesic::FarthestPointParams {
        geodesic::FarthestPointParams {
            n_samples: self.n_probe,
            ..self.sampling
        }
    }

    /// The starts of pair (i, j), in `init` order.
    fn starts(
        &self,
        probe: &JointShape,
        model: &JointShape,
        (i, j): (usize, usize),
        inputs: &Inputs,
    ) -> Result<Vec<Vec<[f64; 3]>>> {
        let x = probe.probe.positions();
        self.init
            .iter()
            .map(|init| {
                if init == IDENTITY {
                    return Ok(x.to_vec());
                }
                if let Ok(records) = inputs.records::<IcpRecord>(init) {
                    let record = records
                        .get(i, j)
                        .ok_or_else(|| anyhow!("{init} has no record of this pair"))?;
                    return Ok(x.iter().map(|&p| record.motion.apply(p)).collect());
                }
                let records = inputs.records::<GmdsRecord>(init)?;
                // Read as (i, j): its forward embedding is i's probe in j's model.
                let record = records
                    .get(i, j)
                    .ok_or_else(|| anyhow!("{init} has no record of this pair"))?;
                gmds_start(&record.forward, &model.model, x.len())
                    .with_context(|| format!("init = \"{init}\""))
            })
            .collect()
    }
}

/// The model points at which a GMDS embedding put the probe's points.
fn gmds_start(
    embedding: &gmds::Embedding,
    model: &joint::Model,
    n_probe: usize,
) -> Result<Vec<[f64; 3]>> {
    if embedding.points.len() != n_probe {
        bail!(
            "the GMDS embedding has {} points but the probe has {n_probe}",
            embedding.points.len()
        );
    }
    embedding
        .points
        .iter()
        .map(|p| {
            let triangle = model.triangles().get(p.triangle as usize).ok_or_else(|| {
                anyhow!(
                    "the GMDS embedding names triangle {}, which the model does not have",
                    p.triangle
                )
            })?;
            let mut z = [0.0; 3];
            for (k, &v) in triangle.iter().enumerate() {
                let corner = model.points()[v as usize];
                for m in 0..3 {
                    z[m] += p.barycentric[k] * corner[m];
                }
            }
            Ok(z)
        })
        .collect()
}

/// A sample mesh's parts: positions, edges (empty for the model) and triangles.
struct Parts {
    positions: Vec<[f64; 3]>,
    edges: Vec<[u32; 2]>,
    triangles: Vec<[u32; 3]>,
}

fn shape_of(
    probe: Parts,
    coarse: Option<(usize, Vec<[u32; 2]>)>,
    given_reference: Option<ndarray::Array2<f64>>,
    model: Parts,
) -> Result<JointShape> {
    let reference = match &given_reference {
        Some(d) => joint::Reference::Given(d.clone()),
        None => joint::Reference::Graph,
    };
    let probe = joint::Probe::new(probe.positions, &probe.edges, probe.triangles, reference)?;
    let (levels, coarse_edges) = match coarse {
        Some((n, edges)) => (Some(joint::Multiresolution::new(&probe, n, &edges)?), edges),
        None => (None, Vec::new()),
    };
    Ok(JointShape {
        probe,
        coarse_edges,
        levels,
        model: joint::Model::new(model.positions, model.triangles)?,
        given_reference,
    })
}

impl Method for Joint {
    type Description = JointShape;
    type Record = JointRecord;

    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "joint"
    }
    fn resolved(&self) -> toml::Table {
        let p = &self.params;
        let (scalarization, scalar_lambda, epsilon) = match self.scalarization {
            joint::Scalarization::LambdaNorm(l) => (ScalarizationKind::LambdaNorm, Some(l), None),
            joint::Scalarization::Area => (ScalarizationKind::Area, None, None),
            joint::Scalarization::Equal => (ScalarizationKind::Equal, None, None),
            joint::Scalarization::FixedIntrinsic(e) => {
                (ScalarizationKind::FixedIntrinsic, None, Some(e))
            }
            joint::Scalarization::Utopia => (ScalarizationKind::Utopia, None, None),
        };
        let (closest, closest_k) = match p.closest {
            joint::ClosestPoint::Surface => (ClosestKind::Surface, None),
            joint::ClosestPoint::InverseDistance { k } => (ClosestKind::InverseDistance, Some(k)),
            joint::ClosestPoint::Facing => (ClosestKind::Facing, None),
        };
        let sampling = Sampling::SampleMesh(self.sampling).keys();
        entry_table(
            sampling,
            &Keys {
                n_probe: Some(self.n_probe),
                n_coarse: Some(self.n_coarse),
                reference: Some(self.reference),
                lambdas: Some(self.lambdas.clone()),
                scalarization: Some(scalarization),
                scalar_lambda,
                epsilon,
                normalize: Some(self.normalize),
                symmetrize: Some(self.symmetrize),
                init: Some(self.init.clone()),
                closest: Some(closest),
                closest_k,
                extrinsic: Some(p.extrinsic),
                coverage_points: p.coverage_points,
                misfit: Some(p.misfit),
                intrinsic: Some(p.intrinsic),
                solver: Some(p.solver),
                max_outer: Some(p.max_outer),
                max_inner: Some(p.max_inner),
                tolerance: Some(p.tolerance),
                safeguard: Some(p.safeguard),
            },
        )
    }
    fn cache_kind(&self) -> &'static str {
        "joint-shape"
    }
    fn describe_key(&self) -> String {
        format!(
            "joint-shape v1 model={} probe={} coarse={} reference={:?}",
            self.sampling.sample_mesh_key(),
            self.probe_sampling().sample_mesh_key(),
            self.n_coarse,
            self.reference
        )
    }
    fn compare_key(&self) -> String {
        // Not the scalarisation: `distance` applies it to the records.
        format!(
            "joint v2 lambdas={:?} init={:?} {:?}",
            self.lambdas, self.init, self.params
        )
    }
    fn is_symmetric(&self) -> bool {
        false
    }
    fn symmetrization(&self) -> eval::Symmetrization {
        self.symmetrize
    }
    fn distance(&self, record: &JointRecord) -> f64 {
        self.scalarization
            .of_points(&record.normalized_frontier(self.normalize))
    }
    fn frontiers(&self) -> Option<&dyn Frontiers> {
        Some(self)
    }
    /// A GMDS start is only meaningful on the same probe and model samples.
    fn check_need(&self, need: &Need, kind: &str, theirs: &toml::Table) -> Result<()> {
        if kind != "gmds" {
            return Ok(());
        }
        let ours = Method::resolved(self);
        for key in ["n_samples", "geodesic", "n_probe"] {
            if theirs.get(key) != ours.get(key) {
                let shown = |t: &toml::Table| t.get(key).map_or("unset".into(), |v| v.to_string());
                bail!(
                    "{} = \"{}\": its {key} is {} but this method's is {}; a GMDS start needs the same samples",
                    need.key,
                    need.method,
                    shown(theirs),
                    shown(&ours)
                );
            }
        }
        Ok(())
    }
    fn needs(&self) -> Vec<Need> {
        self.init
            .iter()
            .filter(|name| name.as_str() != IDENTITY)
            .map(|name| Need {
                key: "init",
                method: name.clone(),
                kinds: &["icp", "gmds"],
            })
            .collect()
    }
    fn describe(&self, shape: &Shape, cache: &Cache) -> Result<Self::Description> {
        shape.require_one_component()?;
        // The model's sample mesh is GMDS's when GMDS ran on the same sampling (its cached
        // surface holds it); otherwise it is made here (without the distance matrix).
        let cached = cached_sampled_surface(shape, &self.sampling, cache);
        let (model_samples, model_positions, model_triangles) = match &cached {
            Some(s) => (s.samples.clone(), s.positions.clone(), s.triangles.clone()),
            None => {
                let m = self.sampling.sample_mesh(&shape.mesh);
                (m.samples, m.positions, m.triangles)
            }
        };
        let probe = self.probe_sampling().sample_mesh(&shape.mesh);
        if probe.samples.len() < self.n_probe {
            bail!(
                "its probe has {} samples, fewer than n_probe = {}: lower n_probe",
                probe.samples.len(),
                self.n_probe
            );
        }
        if model_samples.get(..self.n_probe) != Some(&probe.samples[..]) {
            bail!(
                "its probe samples are not the first n_probe = {} of its model samples (farthest-point order should make them so)",
                self.n_probe
            );
        }
        let given_reference = match self.reference {
            ReferenceKind::Graph => None,
            ReferenceKind::FastMarching => Some(match &cached {
                Some(s) => {
                    ndarray::Array2::from_shape_fn((self.n_probe, self.n_probe), |(i, j)| {
                        s.distances[(i, j)]
                    })
                }
                None => {
                    let solver = self.sampling.geodesic.solver(&shape.mesh);
                    geodesic::sample_distance_matrix(solver.as_ref(), &probe.samples).values
                }
            }),
        };
        let coarse = (self.n_coarse > 0).then(|| {
            let sampling = geodesic::FarthestPointParams {
                n_samples: self.n_coarse,
                ..self.sampling
            };
            (self.n_coarse, sampling.sample_mesh(&shape.mesh).edges)
        });
        shape_of(
            Parts {
                positions: probe.positions,
                edges: probe.edges,
                triangles: probe.triangles,
            },
            coarse,
            given_reference,
            Parts {
                positions: model_positions,
                edges: Vec::new(),
                triangles: model_triangles,
            },
        )
    }
    fn encode_description(&self, shape: &Self::Description, out: &mut Encoder) {
        let flat3 = |t: &[[u32; 3]]| t.iter().flatten().map(|&v| v as usize).collect::<Vec<_>>();
        let edges: Vec<usize> = shape
            .probe
            .edges()
            .iter()
            .flatten()
            .map(|&v| v as usize)
            .collect();
        out.points(shape.probe.positions())
            .usizes(&edges)
            .usizes(&flat3(shape.probe.triangles()))
            .points(shape.model.points())
            .usizes(&flat3(shape.model.triangles()))
            .usizes(
                &shape
                    .coarse_edges
                    .iter()
                    .flatten()
                    .map(|&v| v as usize)
                    .collect::<Vec<_>>(),
            );
        match &shape.given_reference {
            Some(d) => out.bool(true).f64s(&d.iter().copied().collect::<Vec<_>>()),
            None => out.bool(false),
        };
    }
    fn decode_description(&self, input: &mut Decoder) -> Option<Self::Description> {
        let probe_positions = input.points()?;
        let edges = input.usizes()?;
        let probe_triangles = input.usizes()?;
        let model_positions = input.points()?;
        let model_triangles = input.usizes()?;
        let coarse_edges = input.usizes()?;
        let given = if input.bool()? {
            let values = input.f64s()?;
            let n = probe_positions.len();
            Some(ndarray::Array2::from_shape_vec((n, n), values).ok()?)
        } else {
            None
        };
        let fits =
            |v: &[usize], n: usize, k: usize| v.len().is_multiple_of(k) && v.iter().all(|&i| i < n);
        let sound = probe_positions.len() == self.n_probe
            && fits(&edges, probe_positions.len(), 2)
            && fits(&probe_triangles, probe_positions.len(), 3)
            && fits(&model_triangles, model_positions.len(), 3)
            && fits(&coarse_edges, self.n_coarse, 2)
            && (self.n_coarse == 0) == coarse_edges.is_empty();
        if !sound {
            return None;
        }
        let to3 = |v: Vec<usize>| {
            v.chunks(3)
                .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
                .collect::<Vec<_>>()
        };
        let edges = edges
            .chunks(2)
            .map(|e| [e[0] as u32, e[1] as u32])
            .collect();
        let coarse = (self.n_coarse > 0).then(|| {
            let edges = coarse_edges
                .chunks(2)
                .map(|e| [e[0] as u32, e[1] as u32])
                .collect();
            (self.n_coarse, edges)
        });
        shape_of(
            Parts {
                positions: probe_positions,
                edges,
                triangles: to3(probe_triangles),
            },
            coarse,
            given,
            Parts {
                positions: model_positions,
                edges: Vec::new(),
                triangles: to3(model_triangles),
            },
        )
        .ok()
    }
    fn compare(
        &self,
        a: &Self::Description,
        b: &Self::Description,
        pair: (usize, usize),
        inputs: &Inputs,
    ) -> Result<JointRecord> {
        let starts = self.starts(a, b, pair, inputs)?;
        let frontier = self.sweep(a, b, &starts)?;
        Ok(JointRecord::of(&frontier, b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A joint method of these keys (besides small sample counts).
    fn joint(extra: &str) -> Joint {
        let keys: toml::Table =
            toml::from_str(&format!("n_samples = 50\nn_probe = 10\n{extra}")).expect("valid TOML");
        parse_joint("joint", &keys).expect("valid keys")
    }

    fn record() -> JointRecord {
        let point = |lambda, intrinsic, extrinsic| JointPoint {
            lambda,
            intrinsic,
            extrinsic,
            start: 0,
            outer_iterations: 3,
            converged: true,
        };
        JointRecord {
            scale: 2.5,
            model_scale: 10.0,
            points: vec![
                point(0.1, 0.0, 2.0),
                point(1.0, 1.0, 1.0),
                point(10.0, 2.0, 0.0),
            ],
        }
    }

    #[test]
    fn records_round_trip_and_empty_ones_are_refused() {
        let mut out = Encoder::new();
        record().encode(&mut out);
        let bytes = out.finish();
        let mut input = Decoder::new(&bytes);
        assert_eq!(JointRecord::decode(&mut input), Some(record()));
        let mut out = Encoder::new();
        out.f64(1.0).f64(1.0).usize(0);
        let bytes = out.finish();
        assert_eq!(JointRecord::decode(&mut Decoder::new(&bytes)), None);
    }

    #[test]
    fn scalarisations_share_records_and_read_them_differently() {
        // Divided by the probe's diameter alone: the record's numbers as they are.
        let probe = "normalize = \"probe\"\n";
        let (norm, area) = (
            joint(probe),
            joint(&format!("{probe}scalarization = \"area\"")),
        );
        assert_eq!(Method::compare_key(&norm), Method::compare_key(&area));
        assert_ne!(
            Method::compare_key(&norm),
            Method::compare_key(&joint("lambdas = [1.0]"))
        );
        let r = record();
        // The straight frontier from (0, 2) to (2, 0): min(d_int + d_ext) = 2, area 2, and the
        // equal point 1.
        assert_eq!(norm.distance(&r), 2.0);
        assert_eq!(area.distance(&r), 2.0);
        let equal = joint(&format!("{probe}scalarization = \"equal\""));
        assert_eq!(equal.distance(&r), 1.0);
    }

    /// The pair normalisation (the default) divides by the probe's and the model's
    /// diameters, so d(i, j) and d(j, i) share a divisor; it reads the same records as the
    /// probe's.
    #[test]
    fn the_pair_normalisation_rescales_by_the_diameters_ratio() {
        let (probe, pair) = (joint("normalize = \"probe\""), joint(""));
        assert_eq!(Method::compare_key(&probe), Method::compare_key(&pair));
        let r = record();
        // Diameters sqrt(2.5) and sqrt(10): a factor of 1/2.
        assert_eq!(probe.distance(&r), 2.0);
        assert_eq!(pair.distance(&r), 1.0);
    }

    #[test]
    fn bad_keys_are_named() {
        let error = |extra: &str| {
            let keys: toml::Table =
                toml::from_str(&format!("n_samples = 50\nn_probe = 10\n{extra}")).unwrap();
            format!("{:#}", parse("joint", &keys, 1).err().expect("an error"))
        };
        assert!(error("lambdas = []").contains("lambdas"));
        assert!(error("lambdas = [-1.0]").contains("-1"));
        assert!(error("init = [\"icp\", \"icp\"]").contains("twice"));
        assert!(error("epsilon = 0.1").contains("fixed-intrinsic"));
        assert!(error("closest_k = 4").contains("inverse-distance"));
        assert!(error("n_coarse = 20").contains("n_coarse"));
        assert!(error("solver = \"newton\"").contains("solver"));
        assert!(error("extrinsic = \"both\"").contains("extrinsic"));
        assert!(error("extrinsic = \"one-sided\"\ncoverage_points = 5").contains("two-sided"));
        let many = error("extrinsic = \"two-sided\"\ncoverage_points = 51");
        assert!(many.contains("coverage_points = 51"), "{many}");
    }
}
