//! `kind = "d2"`: the D2 shape distribution (Osada et al. 2002), compared by the earth mover's
//! distance; on area samples (Osada's) or farthest-point samples (the paper's, section 5.3).

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::sampling::{Sampling, SamplingRule, farthest_points};
use super::{Configured, Method, Registration, entry_table, parse_entry};
use crate::codec::{Decoder, Encoder};
use crate::dataset::Shape;
use crate::pairwise::Scalar;
use crate::store::Cache;

pub const REGISTRATION: Registration = Registration { kind: "d2", parse };

/// The entry's keys.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Keys {
    /// Random pairs of points.
    #[serde(skip_serializing_if = "Option::is_none")]
    n_pairs: Option<usize>,
    /// Histogram bins (the paper: 125).
    #[serde(skip_serializing_if = "Option::is_none")]
    n_bins: Option<usize>,
    /// `"per-pair"` or a number: the histogram's upper end.
    #[serde(skip_serializing_if = "Option::is_none")]
    range: Option<Range>,
}

/// A histogram range: `"per-pair"` or a number (in the units after preprocessing).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
enum Range {
    Fixed(f64),
    Named(RangeName),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum RangeName {
    PerPair,
}

struct D2 {
    name: String,
    sampling: Sampling,
    params: descriptors::D2Params,
}

fn parse(name: &str, keys: &toml::Table, seed: u64) -> Result<Box<dyn Configured>> {
    let (sampling, keys): (_, Keys) =
        parse_entry(keys, &[("n_points", "the number of points is n_samples")])?;
    let defaults = descriptors::D2Params::default();
    // `"area"` (random, uniform by area; the default) or `"farthest-point"` (the paper's).
    let sampling = Sampling::from_keys(
        sampling,
        &[SamplingRule::Area, SamplingRule::FarthestPoint],
        Some(defaults.n_points),
    )?;
    let n_points = match sampling {
        Sampling::Area(n) => n,
        Sampling::FarthestPoint(p) => p.n_samples,
        _ => unreachable!("only area and farthest-point are allowed"),
    };
    let params = descriptors::D2Params {
        n_points,
        n_pairs: keys.n_pairs.unwrap_or(defaults.n_pairs),
        n_bins: keys.n_bins.unwrap_or(defaults.n_bins),
        range: match keys.range {
            Some(Range::Fixed(max)) => descriptors::D2Range::Fixed(max),
            _ => defaults.range,
        },
        seed,
    };
    params.check()?;
    Ok(Box::new(D2 {
        name: name.to_string(),
        sampling,
        params,
    }))
}

impl Method for D2 {
    type Description = descriptors::D2Descriptor;
    type Record = Scalar;

    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "d2"
    }
    fn resolved(&self) -> toml::Table {
        entry_table(
            self.sampling.keys(),
            &Keys {
                n_pairs: Some(self.params.n_pairs),
                n_bins: Some(self.params.n_bins),
                range: Some(match self.params.range {
                    descriptors::D2Range::Fixed(max) => Range::Fixed(max),
                    descriptors::D2Range::PerPair => Range::Named(RangeName::PerPair),
                }),
            },
        )
    }
    fn cache_kind(&self) -> &'static str {
        "d2"
    }
    fn describe_key(&self) -> String {
        let p = &self.params;
        let points = match &self.sampling {
            Sampling::FarthestPoint(fps) => fps.every_component_key(),
            _ => format!("area n={}", p.n_points),
        };
        format!("d2 v2 {points} pairs={} seed={}", p.n_pairs, p.seed)
    }
    fn compare_key(&self) -> String {
        format!("bins={} range={:?}", self.params.n_bins, self.params.range)
    }
    fn is_symmetric(&self) -> bool {
        true
    }
    fn symmetrization(&self) -> eval::Symmetrization {
        eval::Symmetrization::Max
    }
    fn describe(&self, shape: &Shape, cache: &Cache) -> Result<Self::Description> {
        Ok(match &self.sampling {
            Sampling::FarthestPoint(fps) => {
                let points: Vec<[f64; 3]> = farthest_points(shape, fps, cache)?
                    .into_iter()
                    .map(|v| shape.mesh.position(v))
                    .collect();
                descriptors::d2_describe_points(&points, &self.params)?
            }
            _ => descriptors::d2_describe(&shape.mesh, &self.params)?,
        })
    }
    fn encode_description(&self, description: &Self::Description, out: &mut Encoder) {
        out.f64s(&description.distances);
    }
    fn decode_description(&self, input: &mut Decoder) -> Option<Self::Description> {
        let distances = input.f64s()?;
        let sound = !distances.is_empty()
            && distances.iter().all(|d| d.is_finite() && *d >= 0.0)
            && distances.is_sorted();
        sound.then_some(descriptors::D2Descriptor { distances })
    }
    fn compare(
        &self,
        a: &Self::Description,
        b: &Self::Description,
        _pair: (usize, usize),
        _inputs: &super::Inputs,
    ) -> Result<Scalar> {
        Ok(Scalar::exact(descriptors::d2_distance(a, b, &self.params)?))
    }
}
