//! `kind = "shape-dna"`: the first Laplace–Beltrami eigenvalues (Reuter et al. 2006), on the
//! full-resolution mesh or on the paper's sample mesh of farthest-point samples (section 5.3:
//! 500 points).

use anyhow::{Result, anyhow, bail};
use serde::{Deserialize, Serialize};

use super::sampling::{Sampling, SamplingRule};
use super::{Configured, Inputs, Method, Registration, entry_table, parse_entry};
use crate::codec::{Decoder, Encoder};
use crate::dataset::Shape;
use crate::pairwise::Scalar;
use crate::store::Cache;

pub const REGISTRATION: Registration = Registration {
    kind: "shape-dna",
    parse,
};

/// The entry's keys.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Keys {
    /// Nonzero eigenvalues kept (the paper: 20).
    #[serde(skip_serializing_if = "Option::is_none")]
    n_eigenvalues: Option<usize>,
    /// Lumped instead of consistent mass matrix.
    #[serde(skip_serializing_if = "Option::is_none")]
    lumped_mass: Option<bool>,
    /// Multiply eigenvalues by the area (scale invariance).
    #[serde(skip_serializing_if = "Option::is_none")]
    normalize_area: Option<bool>,
    /// Divide the i-th eigenvalue by i.
    #[serde(skip_serializing_if = "Option::is_none")]
    reweight: Option<bool>,
    /// `"euclidean"` (the paper) or `"relative"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    comparison: Option<Comparison>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum Comparison {
    Euclidean,
    Relative,
}

struct ShapeDna {
    name: String,
    sampling: Sampling,
    params: descriptors::ShapeDnaParams,
}

fn parse(name: &str, keys: &toml::Table, seed: u64) -> Result<Box<dyn Configured>> {
    let (sampling, keys): (_, Keys) = parse_entry(
        keys,
        &[(
            "subsample",
            "subsample = N is now sampling = \"sample-mesh\" with n_samples = N \
             (and subsample = 0 is sampling = \"full-mesh\")",
        )],
    )?;
    // `"full-mesh"` (the default) or `"sample-mesh"` (the paper's, which needs `n_samples`).
    let sampling = Sampling::from_keys(
        sampling,
        &[SamplingRule::FullMesh, SamplingRule::SampleMesh],
        None,
    )?;
    let d = descriptors::ShapeDnaParams::default();
    let params = descriptors::ShapeDnaParams {
        n_eigenvalues: keys.n_eigenvalues.unwrap_or(d.n_eigenvalues),
        lumped_mass: keys.lumped_mass.unwrap_or(d.lumped_mass),
        normalize_area: keys.normalize_area.unwrap_or(d.normalize_area),
        reweight: keys.reweight.unwrap_or(d.reweight),
        comparison: match keys.comparison {
            Some(Comparison::Relative) => descriptors::SpectrumComparison::Relative,
            Some(Comparison::Euclidean) => descriptors::SpectrumComparison::Euclidean,
            None => d.comparison,
        },
        eigen: descriptors::EigenParams { seed, ..d.eigen },
    };
    let n = params.n_eigenvalues;
    if n == 0 {
        bail!("n_eigenvalues must be >= 1");
    }
    if let Sampling::SampleMesh(fps) = sampling
        && fps.n_samples <= n + 1
    {
        bail!(
            "n_samples = {}: a sample mesh needs more than n_eigenvalues + 1 = {} samples",
            fps.n_samples,
            n + 1
        );
    }
    Ok(Box::new(ShapeDna {
        name: name.to_string(),
        sampling,
        params,
    }))
}

impl Method for ShapeDna {
    type Description = descriptors::ShapeDna;
    type Record = Scalar;

    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "shape-dna"
    }
    fn resolved(&self) -> toml::Table {
        let p = &self.params;
        entry_table(
            self.sampling.keys(),
            &Keys {
                n_eigenvalues: Some(p.n_eigenvalues),
                lumped_mass: Some(p.lumped_mass),
                normalize_area: Some(p.normalize_area),
                reweight: Some(p.reweight),
                comparison: Some(match p.comparison {
                    descriptors::SpectrumComparison::Euclidean => Comparison::Euclidean,
                    descriptors::SpectrumComparison::Relative => Comparison::Relative,
                }),
            },
        )
    }
    fn cache_kind(&self) -> &'static str {
        "shape-dna"
    }
    fn describe_key(&self) -> String {
        let p = &self.params;
        let mesh = match &self.sampling {
            Sampling::SampleMesh(fps) => fps.sample_mesh_key(),
            _ => "full-mesh".into(),
        };
        format!(
            "shape-dna v3 n={} {mesh} lumped={} area={} reweight={} eigen={:?}",
            p.n_eigenvalues, p.lumped_mass, p.normalize_area, p.reweight, p.eigen
        )
    }
    fn compare_key(&self) -> String {
        format!("comparison={:?}", self.params.comparison)
    }
    fn is_symmetric(&self) -> bool {
        true
    }
    fn symmetrization(&self) -> eval::Symmetrization {
        eval::Symmetrization::Max
    }
    fn describe(&self, shape: &Shape, _cache: &Cache) -> Result<Self::Description> {
        let coarse;
        let mesh = match &self.sampling {
            Sampling::SampleMesh(fps) => {
                // The full mesh's spectrum is that of every component (see ARCHITECTURE.md);
                // a sample mesh covers one.
                shape.require_one_component()?;
                let samples = fps.sample_mesh(&shape.mesh);
                coarse = samples.to_mesh().map_err(|e| {
                    anyhow!(
                        "its {}-sample mesh is not a valid mesh ({e}); topology: {:?}",
                        fps.n_samples,
                        samples.topology
                    )
                })?;
                &coarse
            }
            _ => &shape.mesh,
        };
        Ok(descriptors::shape_dna(mesh, &self.params)?)
    }
    fn encode_description(&self, dna: &Self::Description, out: &mut Encoder) {
        out.f64s(&dna.values).bool(dna.converged);
    }
    fn decode_description(&self, input: &mut Decoder) -> Option<Self::Description> {
        let values = input.f64s()?;
        let converged = input.bool()?;
        let sound = !values.is_empty()
            && values.len() <= self.params.n_eigenvalues
            && values.iter().all(|v| v.is_finite());
        sound.then_some(descriptors::ShapeDna { values, converged })
    }
    fn compare(
        &self,
        a: &Self::Description,
        b: &Self::Description,
        _pair: (usize, usize),
        _inputs: &Inputs,
    ) -> Result<Scalar> {
        Ok(Scalar {
            value: descriptors::shape_dna_distance(a, b, self.params.comparison),
            converged: a.converged && b.converged,
        })
    }
}
