//! `kind = "gmds"`: the intrinsic distance, Gromov–Hausdorff by generalized MDS (the paper's
//! eqs. 11–14): each shape's probe (its first `n_probe` farthest-point samples) embedded into
//! the other's sample mesh of `n_samples` points, both ways, with the cross term of eq. 13.
//! Symmetric: one comparison per pair computes both directions.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};

use super::sampling::{
    DistancesOn, SAMPLED_SURFACE_KIND, SampledSurface, Sampling, sampled_surface_key,
};
use super::{Configured, Inputs, Method, Registration, entry_table, parse_entry};
use crate::codec::{Decoder, Encoder};
use crate::dataset::Shape;
use crate::pairwise::Record;
use crate::store::Cache;

pub const REGISTRATION: Registration = Registration {
    kind: "gmds",
    parse,
};

/// The entry's keys.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Keys {
    /// Where the distances between samples are measured: `"surface"` or `"sample-mesh"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    distances_on: Option<DistancesOn>,
    /// Probe points per shape (the paper: 100).
    #[serde(skip_serializing_if = "Option::is_none")]
    n_probe: Option<usize>,
    /// `"three-point"` or `"bilinear"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    interpolation: Option<gmds::Interpolation>,
    /// The exponent p of the distortion (2 to 64).
    #[serde(skip_serializing_if = "Option::is_none")]
    norm: Option<f64>,
    /// `"elastic"`, `"sammon"` or `"uniform"` weights of the stress.
    #[serde(skip_serializing_if = "Option::is_none")]
    weighting: Option<gmds::Weighting>,
    /// Include dis(φ, ψ) of eq. 13.
    #[serde(skip_serializing_if = "Option::is_none")]
    cross_term: Option<bool>,
    /// Probe extremities matched by the start search.
    #[serde(skip_serializing_if = "Option::is_none")]
    n_extremities: Option<usize>,
    /// Model extremities they may go to.
    #[serde(skip_serializing_if = "Option::is_none")]
    n_model_extremities: Option<usize>,
    /// Assignments of extremities placed in full and scored.
    #[serde(skip_serializing_if = "Option::is_none")]
    n_assignments: Option<usize>,
    /// Assignments the search keeps, ranked by their first points (0: `n_assignments`).
    #[serde(skip_serializing_if = "Option::is_none")]
    n_searched: Option<usize>,
    /// Probe points placed to rank the searched assignments.
    #[serde(skip_serializing_if = "Option::is_none")]
    n_prefix: Option<usize>,
    /// Starts refined per direction.
    #[serde(skip_serializing_if = "Option::is_none")]
    n_starts: Option<usize>,
    /// Probe points of the coarse level (0: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    n_coarse: Option<usize>,
    /// Refinement rounds end with jumps to the best sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    jumps: Option<bool>,
    /// How starts place the probe's points: `"extremities"`, `"sequential"` or `"both"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    placement: Option<gmds::Placement>,
    /// Placed points besides the extremities that sequential placement fits each point
    /// against, its nearest (0: all).
    #[serde(skip_serializing_if = "Option::is_none")]
    n_anchors: Option<usize>,
    /// Weight of the distance-distribution bound in the assignment search (0: off).
    #[serde(skip_serializing_if = "Option::is_none")]
    histogram_weight: Option<f64>,
    /// Most sweeps per refinement.
    #[serde(skip_serializing_if = "Option::is_none")]
    max_iterations: Option<usize>,
    /// Relative stress decrease of a sweep below which it has converged.
    #[serde(skip_serializing_if = "Option::is_none")]
    tolerance: Option<f64>,
}

struct Gmds {
    name: String,
    sampling: geodesic::FarthestPointParams,
    distances_on: DistancesOn,
    params: gmds::GmdsParams,
}

fn parse(name: &str, keys: &toml::Table, _seed: u64) -> Result<Box<dyn Configured>> {
    // `sampling = "sample-mesh"` only: the model is a sample mesh.
    let (sampling, keys): (_, Keys) = parse_entry(keys, &[])?;
    let sampling = sampling.sample_mesh(geodesic::FarthestPointParams::default().n_samples)?;
    let d = gmds::GmdsParams::default();
    let params = gmds::GmdsParams {
        n_probe: keys.n_probe.unwrap_or(d.n_probe),
        interpolation: keys.interpolation.unwrap_or(d.interpolation),
        norm: keys.norm.unwrap_or(d.norm),
        weighting: keys.weighting.unwrap_or(d.weighting),
        cross_term: keys.cross_term.unwrap_or(d.cross_term),
        n_extremities: keys.n_extremities.unwrap_or(d.n_extremities),
        n_model_extremities: keys.n_model_extremities.unwrap_or(d.n_model_extremities),
        n_assignments: keys.n_assignments.unwrap_or(d.n_assignments),
        n_searched: keys.n_searched.unwrap_or(d.n_searched),
        n_prefix: keys.n_prefix.unwrap_or(d.n_prefix),
        n_starts: keys.n_starts.unwrap_or(d.n_starts),
        n_coarse: keys.n_coarse.unwrap_or(d.n_coarse),
        jumps: keys.jumps.unwrap_or(d.jumps),
        placement: keys.placement.unwrap_or(d.placement),
        n_anchors: keys.n_anchors.unwrap_or(d.n_anchors),
        histogram_weight: keys.histogram_weight.unwrap_or(d.histogram_weight),
        max_iterations: keys.max_iterations.unwrap_or(d.max_iterations),
        tolerance: keys.tolerance.unwrap_or(d.tolerance),
    };
    params.check()?;
    if params.n_probe > sampling.n_samples {
        bail!(
            "n_probe = {} is more than n_samples = {}: the probe is the first n_probe of the model's samples",
            params.n_probe,
            sampling.n_samples
        );
    }
    if params.n_model_extremities > sampling.n_samples {
        bail!(
            "n_model_extremities = {} is more than n_samples = {}",
            params.n_model_extremities,
            sampling.n_samples
        );
    }
    Ok(Box::new(Gmds {
        name: name.to_string(),
        sampling,
        distances_on: keys.distances_on.unwrap_or_default(),
        params,
    }))
}

/// What GMDS keeps of a pair (i, j): the distance and both embeddings, i's probe into j's
/// model (`forward`) and j's into i's (`backward`).
#[derive(Debug, Clone, PartialEq)]
pub struct GmdsRecord {
    /// `½ max{dis φ, dis ψ, dis(φ, ψ)}`.
    pub value: f64,
    /// φ.
    pub forward: gmds::Embedding,
    /// ψ.
    pub backward: gmds::Embedding,
    /// dis(φ, ψ), when configured.
    pub cross: Option<f64>,
}

fn encode_embedding(e: &gmds::Embedding, out: &mut Encoder) {
    out.usize(e.points.len());
    for p in &e.points {
        out.usize(p.triangle as usize);
        for &b in &p.barycentric {
            out.f64(b);
        }
    }
    out.f64(e.stress)
        .f64(e.distortion)
        .usize(e.iterations)
        .bool(e.converged)
        .usize(e.start);
}

fn decode_embedding(input: &mut Decoder) -> Option<gmds::Embedding> {
    let n = input.usize()?;
    if n > 1 << 24 {
        return None;
    }
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        let triangle = u32::try_from(input.usize()?).ok()?;
        let barycentric = [input.f64()?, input.f64()?, input.f64()?];
        points.push(gmds::SurfacePoint {
            triangle,
            barycentric,
        });
    }
    Some(gmds::Embedding {
        points,
        stress: input.f64()?,
        distortion: input.f64()?,
        iterations: input.usize()?,
        converged: input.bool()?,
        start: input.usize()?,
    })
}

impl Record for GmdsRecord {
    fn distance(&self) -> f64 {
        self.value
    }
    fn converged(&self) -> bool {
        self.forward.converged && self.backward.converged
    }
    fn encode(&self, out: &mut Encoder) {
        out.f64(self.value);
        encode_embedding(&self.forward, out);
        encode_embedding(&self.backward, out);
        out.bool(self.cross.is_some())
            .f64(self.cross.unwrap_or(0.0));
    }
    fn decode(input: &mut Decoder) -> Option<Self> {
        let value = input.f64()?;
        let forward = decode_embedding(input)?;
        let backward = decode_embedding(input)?;
        let has_cross = input.bool()?;
        let cross = input.f64()?;
        Some(Self {
            value,
            forward,
            backward,
            cross: has_cross.then_some(cross),
        })
    }
    /// (j, i) from (i, j): j's probe into i's model becomes the forward embedding.
    fn reversed(&self) -> Self {
        Self {
            value: self.value,
            forward: self.backward.clone(),
            backward: self.forward.clone(),
            cross: self.cross,
        }
    }
}

/// A shape as GMDS sees it: its model, and what the shared sampled-surface entry holds besides
/// (kept so that the entry GMDS writes serves other methods of the same sampling).
pub struct GmdsShape {
    samples: Vec<usize>,
    edges: Vec<[u32; 2]>,
    model: gmds::Model,
}

impl GmdsShape {
    /// The model: sample mesh and distances (its first `n_probe` samples are the probe).
    pub fn model(&self) -> &gmds::Model {
        &self.model
    }
}

fn shape_of(surface: SampledSurface) -> Result<GmdsShape> {
    let SampledSurface {
        samples,
        positions,
        triangles,
        edges,
        distances,
    } = surface;
    Ok(GmdsShape {
        samples,
        edges,
        model: gmds::Model::new(positions, triangles, distances)?,
    })
}

/// The version of GMDS's records: bump it when their content changes for the same parameters
/// (the golden test in `src/golden.rs` fails until it is). v2: the cross term summed in a fixed
/// order, so that a pair gives the same record either way round.
const GMDS_KEY_VERSION: &str = "gmds v2";

/// The key of a pair's record: the version, the parameters of the first search as it printed
/// them, then each parameter added since, where it differs from what that search did, so that
/// the records made before a parameter existed stay valid. `n_coarse` and `jumps` were added
/// together and are written together, as are `n_searched` and `n_prefix` (which has no effect
/// unless the search keeps more than `n_assignments`).
fn compare_key(params: &gmds::GmdsParams) -> String {
    #[derive(Debug)]
    #[allow(dead_code)] // Read through Debug only.
    struct GmdsParams {
        n_probe: usize,
        interpolation: gmds::Interpolation,
        norm: f64,
        weighting: gmds::Weighting,
        cross_term: bool,
        n_extremities: usize,
        n_model_extremities: usize,
        n_assignments: usize,
        n_starts: usize,
        max_iterations: usize,
        tolerance: f64,
    }
    let p = params;
    let mut key = format!(
        "{GMDS_KEY_VERSION} {:?}",
        GmdsParams {
            n_probe: p.n_probe,
            interpolation: p.interpolation,
            norm: p.norm,
            weighting: p.weighting,
            cross_term: p.cross_term,
            n_extremities: p.n_extremities,
            n_model_extremities: p.n_model_extremities,
            n_assignments: p.n_assignments,
            n_starts: p.n_starts,
            max_iterations: p.max_iterations,
            tolerance: p.tolerance,
        }
    );
    if p.n_coarse != 0 || p.jumps {
        key += &format!(" n_coarse={} jumps={}", p.n_coarse, p.jumps);
    }
    if p.placement != gmds::Placement::Extremities {
        key += &format!(" placement={}", p.placement.name());
    }
    if p.n_anchors != 0 {
        key += &format!(" n_anchors={}", p.n_anchors);
    }
    if p.histogram_weight != 0.0 {
        key += &format!(" histogram_weight={:?}", p.histogram_weight);
    }
    if p.n_searched > p.n_assignments {
        key += &format!(" n_searched={} n_prefix={}", p.n_searched, p.n_prefix);
    }
    key
}

impl Method for Gmds {
    type Description = GmdsShape;
    type Record = GmdsRecord;

    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "gmds"
    }
    fn resolved(&self) -> toml::Table {
        let p = &self.params;
        let sampling = Sampling::SampleMesh(self.sampling).keys();
        entry_table(
            sampling,
            &Keys {
                distances_on: Some(self.distances_on),
                n_probe: Some(p.n_probe),
                interpolation: Some(p.interpolation),
                norm: Some(p.norm),
                weighting: Some(p.weighting),
                cross_term: Some(p.cross_term),
                n_extremities: Some(p.n_extremities),
                n_model_extremities: Some(p.n_model_extremities),
                n_assignments: Some(p.n_assignments),
                n_searched: Some(p.n_searched),
                n_prefix: Some(p.n_prefix),
                n_starts: Some(p.n_starts),
                n_coarse: Some(p.n_coarse),
                jumps: Some(p.jumps),
                placement: Some(p.placement),
                n_anchors: Some(p.n_anchors),
                histogram_weight: Some(p.histogram_weight),
                max_iterations: Some(p.max_iterations),
                tolerance: Some(p.tolerance),
            },
        )
    }
    fn cache_kind(&self) -> &'static str {
        SAMPLED_SURFACE_KIND
    }
    fn describe_key(&self) -> String {
        sampled_surface_key(&self.sampling, self.distances_on)
    }
    fn compare_key(&self) -> String {
        compare_key(&self.params)
    }
    fn is_symmetric(&self) -> bool {
        true
    }
    fn symmetrization(&self) -> eval::Symmetrization {
        // Symmetric by construction (both directions in one record).
        eval::Symmetrization::Max
    }
    fn describe(&self, shape: &Shape, _cache: &Cache) -> Result<Self::Description> {
        shape.require_one_component()?;
        let surface = SampledSurface::new(shape, &self.sampling, self.distances_on)?;
        let found = surface.samples.len();
        if found < self.params.n_probe {
            bail!(
                "its sample mesh has {found} samples (the mesh has {} vertices), fewer than n_probe = {}: lower n_probe",
                shape.mesh.n_vertices(),
                self.params.n_probe
            );
        }
        shape_of(surface)
    }
    fn encode_description(&self, shape: &Self::Description, out: &mut Encoder) {
        SampledSurface::encode_parts(
            &shape.samples,
            shape.model.positions(),
            shape.model.triangles(),
            &shape.edges,
            shape.model.distances(),
            out,
        );
    }
    fn decode_description(&self, input: &mut Decoder) -> Option<Self::Description> {
        let surface = SampledSurface::decode(input)?;
        (surface.samples.len() >= self.params.n_probe)
            .then(|| shape_of(surface).ok())
            .flatten()
    }
    fn compare(
        &self,
        a: &Self::Description,
        b: &Self::Description,
        _pair: (usize, usize),
        _inputs: &Inputs,
    ) -> Result<GmdsRecord> {
        let result = gmds::intrinsic_distance(&a.model, &b.model, &self.params)?;
        Ok(GmdsRecord {
            value: result.distance,
            forward: result.forward,
            backward: result.backward,
            cross: result.cross,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_search_keeps_the_key_of_records_made_before_later_parameters() {
        let d = gmds::GmdsParams {
            n_model_extremities: 12,
            placement: gmds::Placement::Extremities,
            n_anchors: 0,
            histogram_weight: 0.0,
            n_searched: 0,
            // The weights of the records made with the first search.
            weighting: gmds::Weighting::Sammon,
            ..gmds::GmdsParams::default()
        };
        assert_eq!(
            compare_key(&d),
            "gmds v2 GmdsParams { n_probe: 100, interpolation: ThreePoint, norm: 2.0, \
             weighting: Sammon, cross_term: true, n_extremities: 6, n_model_extremities: 12, \
             n_assignments: 32, n_starts: 4, max_iterations: 100, tolerance: 0.0001 }"
        );
        let jumps = compare_key(&gmds::GmdsParams { jumps: true, ..d });
        let coarse = compare_key(&gmds::GmdsParams { n_coarse: 20, ..d });
        assert!(jumps.ends_with("n_coarse=0 jumps=true"), "{jumps}");
        assert!(coarse.ends_with("n_coarse=20 jumps=false"), "{coarse}");
        let placement = compare_key(&gmds::GmdsParams {
            placement: gmds::Placement::Both,
            histogram_weight: 1.0,
            ..d
        });
        assert!(
            placement.ends_with("} placement=both histogram_weight=1.0"),
            "{placement}"
        );
        // The search keeping only the assignments placed in full is the search before it.
        assert_eq!(
            compare_key(&gmds::GmdsParams {
                n_searched: 32,
                n_prefix: 40,
                ..d
            }),
            compare_key(&d)
        );
        let searched = compare_key(&gmds::GmdsParams {
            n_searched: 128,
            ..d
        });
        assert!(
            searched.ends_with("} n_searched=128 n_prefix=15"),
            "{searched}"
        );
    }
}
