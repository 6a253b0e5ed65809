//! `kind = "icp"`: the extrinsic distance after the best rigid motion (the paper's eqs. 5–8), by
//! ICP on farthest-point samples. Asymmetric: d(i, j) moves shape i onto shape j.

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::sampling::{Sampling, farthest_points};
use super::{Configured, Inputs, Method, Registration, entry_table, parse_entry};
use crate::codec::{Decoder, Encoder};
use crate::dataset::Shape;
use crate::pairwise::Record;
use crate::store::Cache;

pub const REGISTRATION: Registration = Registration { kind: "icp", parse };

/// The entry's keys.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Keys {
    /// `"point-to-point"` or `"point-to-plane"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    variant: Option<Variant>,
    /// Most iterations per start.
    #[serde(skip_serializing_if = "Option::is_none")]
    max_iterations: Option<usize>,
    /// Relative improvement below which it stops.
    #[serde(skip_serializing_if = "Option::is_none")]
    tolerance: Option<f64>,
    /// Start from the four principal-axis alignments.
    #[serde(skip_serializing_if = "Option::is_none")]
    principal_axes: Option<bool>,
    /// Further random starting rotations.
    #[serde(skip_serializing_if = "Option::is_none")]
    extra_rotations: Option<usize>,
    /// Share of the worst correspondences ignored (fit and `trimmed-rms`).
    #[serde(skip_serializing_if = "Option::is_none")]
    trim: Option<f64>,
    /// `"rms"`, `"hausdorff"` or `"trimmed-rms"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    distance: Option<DistanceKind>,
    /// `"max"`, `"mean"` or `"min"` of d(i, j) and d(j, i).
    #[serde(skip_serializing_if = "Option::is_none")]
    symmetrize: Option<eval::Symmetrization>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum Variant {
    PointToPoint,
    PointToPlane,
}

/// Which extrinsic distance is reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum DistanceKind {
    /// Root mean square closest-point distance: the ICP criterion itself.
    #[default]
    Rms,
    /// The largest closest-point distance (non-symmetric Hausdorff, eq. 6).
    Hausdorff,
    /// Root mean square over the closest `1 - trim` share.
    TrimmedRms,
}

struct Icp {
    name: String,
    sampling: geodesic::FarthestPointParams,
    params: icp::IcpParams,
    distance: DistanceKind,
    symmetrize: eval::Symmetrization,
}

fn parse(name: &str, keys: &toml::Table, seed: u64) -> Result<Box<dyn Configured>> {
    // `sampling = "farthest-point"` only: ICP needs vertex normals.
    let (sampling, keys): (_, Keys) = parse_entry(keys, &[])?;
    let sampling = sampling.farthest_point(geodesic::FarthestPointParams::default().n_samples)?;
    let d = icp::IcpParams::default();
    let params = icp::IcpParams {
        variant: match keys.variant {
            Some(Variant::PointToPlane) => icp::IcpVariant::PointToPlane,
            Some(Variant::PointToPoint) => icp::IcpVariant::PointToPoint,
            None => d.variant,
        },
        max_iterations: keys.max_iterations.unwrap_or(d.max_iterations),
        tolerance: keys.tolerance.unwrap_or(d.tolerance),
        principal_axes: keys.principal_axes.unwrap_or(d.principal_axes),
        extra_rotations: keys.extra_rotations.unwrap_or(d.extra_rotations),
        trim: keys.trim.unwrap_or(d.trim),
        seed,
        ..d
    };
    params.check()?;
    Ok(Box::new(Icp {
        name: name.to_string(),
        sampling,
        params,
        distance: keys.distance.unwrap_or_default(),
        // The larger of the two directions: the Hausdorff-type symmetrisation of eq. 7.
        symmetrize: keys.symmetrize.unwrap_or(eval::Symmetrization::Max),
    }))
}

/// What ICP keeps of a pair: the rigid motion that moves the probe onto the model and the
/// distances after it.
#[derive(Debug, Clone, PartialEq)]
pub struct IcpRecord {
    /// The configured distance (`distance` key).
    pub value: f64,
    /// Whether the winning start met the tolerance.
    pub converged: bool,
    /// Probe -> model.
    pub motion: mesh::RigidMotion,
    /// The three extrinsic distances after the motion.
    pub distances: icp::ExtrinsicDistances,
    /// Iterations of the winning start.
    pub iterations: usize,
}

impl Record for IcpRecord {
    fn distance(&self) -> f64 {
        self.value
    }
    fn converged(&self) -> bool {
        self.converged
    }
    fn encode(&self, out: &mut Encoder) {
        out.f64(self.value).bool(self.converged);
        for row in &self.motion.rotation {
            for &c in row {
                out.f64(c);
            }
        }
        for &c in &self.motion.translation {
            out.f64(c);
        }
        let d = &self.distances;
        out.f64(d.mean_squared)
            .f64(d.rms)
            .f64(d.hausdorff)
            .f64(d.trimmed_rms)
            .usize(self.iterations);
    }
    fn decode(input: &mut Decoder) -> Option<Self> {
        let value = input.f64()?;
        let converged = input.bool()?;
        let mut rotation = [[0.0; 3]; 3];
        for row in &mut rotation {
            for c in row {
                *c = input.f64()?;
            }
        }
        let translation = [input.f64()?, input.f64()?, input.f64()?];
        Some(Self {
            value,
            converged,
            motion: mesh::RigidMotion {
                rotation,
                translation,
            },
            distances: icp::ExtrinsicDistances {
                mean_squared: input.f64()?,
                rms: input.f64()?,
                hausdorff: input.f64()?,
                trimmed_rms: input.f64()?,
            },
            iterations: input.usize()?,
        })
    }
    /// ICP is directed (a record per ordered pair), so its records are never turned round.
    fn reversed(&self) -> Self {
        self.clone()
    }
}

impl Method for Icp {
    type Description = icp::IcpTarget;
    type Record = IcpRecord;

    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "icp"
    }
    fn resolved(&self) -> toml::Table {
        let p = &self.params;
        let sampling = Sampling::FarthestPoint(self.sampling).keys();
        entry_table(
            sampling,
            &Keys {
                variant: Some(match p.variant {
                    icp::IcpVariant::PointToPoint => Variant::PointToPoint,
                    icp::IcpVariant::PointToPlane => Variant::PointToPlane,
                }),
                max_iterations: Some(p.max_iterations),
                tolerance: Some(p.tolerance),
                principal_axes: Some(p.principal_axes),
                extra_rotations: Some(p.extra_rotations),
                trim: Some(p.trim),
                distance: Some(self.distance),
                symmetrize: Some(self.symmetrize),
            },
        )
    }
    fn cache_kind(&self) -> &'static str {
        "icp-samples"
    }
    fn describe_key(&self) -> String {
        format!("icp-samples v4 {}", self.sampling.every_component_key())
    }
    fn compare_key(&self) -> String {
        format!("icp v1 {:?} distance={:?}", self.params, self.distance)
    }
    fn is_symmetric(&self) -> bool {
        false
    }
    fn symmetrization(&self) -> eval::Symmetrization {
        self.symmetrize
    }
    fn describe(&self, shape: &Shape, cache: &Cache) -> Result<Self::Description> {
        let normals = shape.mesh.vertex_normals();
        let (points, normals) = farthest_points(shape, &self.sampling, cache)?
            .into_iter()
            .map(|v| (shape.mesh.position(v), normals[v]))
            .unzip();
        Ok(icp::IcpTarget::new(points, Some(normals)))
    }
    fn encode_description(&self, target: &Self::Description, out: &mut Encoder) {
        out.points(target.points())
            .points(target.normals().expect("made with normals"));
    }
    fn decode_description(&self, input: &mut Decoder) -> Option<Self::Description> {
        let points = input.points()?;
        let normals = input.points()?;
        let finite = |p: &[[f64; 3]]| p.iter().flatten().all(|c| c.is_finite());
        let sound = !points.is_empty()
            && normals.len() == points.len()
            && finite(&points)
            && finite(&normals);
        sound.then(|| icp::IcpTarget::new(points, Some(normals)))
    }
    fn compare(
        &self,
        source: &Self::Description,
        target: &Self::Description,
        _pair: (usize, usize),
        _inputs: &Inputs,
    ) -> Result<IcpRecord> {
        let alignment = icp::align(source.points(), target, &self.params)?;
        let distances =
            icp::extrinsic_distances(source.points(), &alignment.motion, target, self.params.trim);
        Ok(IcpRecord {
            value: match self.distance {
                DistanceKind::Rms => distances.rms,
                DistanceKind::Hausdorff => distances.hausdorff,
                DistanceKind::TrimmedRms => distances.trimmed_rms,
            },
            converged: alignment.converged,
            motion: alignment.motion,
            distances,
            iterations: alignment.iterations,
        })
    }
}
