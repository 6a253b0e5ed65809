//! The methods the runner knows, each in two phases: describe every shape once (cached on
//! disk), then compare descriptions pairwise.

use anyhow::{Result, anyhow};

use crate::config::{MethodConfig, MethodKind, RangeConfig};
use crate::dataset::Shape;
use crate::store::{Cache, bytes_to_f64s, f64s_to_bytes, sha256_hex};

/// A configured method.
#[derive(Debug, Clone)]
pub enum Method {
    /// D2 shape distribution.
    D2 {
        /// Label.
        name: String,
        /// Parameters.
        params: descriptors::D2Params,
    },
}

/// One shape's description under one method.
#[derive(Debug, Clone)]
pub enum Description {
    /// D2's sorted distances.
    D2(descriptors::D2Descriptor),
}

impl Method {
    /// The method a config entry describes; `seed` is the experiment's.
    pub fn from_config(config: &MethodConfig, seed: u64) -> Method {
        let r = config.resolved();
        match r.kind {
            MethodKind::D2 => {
                let d = descriptors::D2Params::default();
                Method::D2 {
                    name: r.name(),
                    params: descriptors::D2Params {
                        n_points: r.n_points.unwrap_or(d.n_points),
                        n_pairs: r.n_pairs.unwrap_or(d.n_pairs),
                        n_bins: r.n_bins.unwrap_or(d.n_bins),
                        range: match r.range {
                            Some(RangeConfig::Fixed(max)) => descriptors::D2Range::Fixed(max),
                            _ => descriptors::D2Range::PerPair,
                        },
                        seed,
                    },
                }
            }
        }
    }

    /// The label in outputs.
    pub fn name(&self) -> &str {
        match self {
            Method::D2 { name, .. } => name,
        }
    }

    /// Whether d(i, j) = d(j, i) by construction (then only i < j is computed).
    pub fn is_symmetric(&self) -> bool {
        match self {
            Method::D2 { .. } => true,
        }
    }

    /// The parameters that a description depends on, as text (part of cache keys).
    fn describe_key(&self) -> String {
        match self {
            Method::D2 { params, .. } => format!(
                "d2 v1 points={} pairs={} seed={}",
                params.n_points, params.n_pairs, params.seed
            ),
        }
    }

    /// Everything the distances depend on, as text: the key of a resumable pairwise run.
    pub fn compare_key(&self) -> String {
        match self {
            Method::D2 { params, .. } => format!(
                "{} bins={} range={:?}",
                self.describe_key(),
                params.n_bins,
                params.range
            ),
        }
    }

    /// Describes a shape, from the cache when it is there.
    pub fn describe(&self, shape: &Shape, cache: &Cache) -> Result<Description> {
        let key = sha256_hex(format!("{}|{}", shape.hash, self.describe_key()).as_bytes());
        let kind = match self {
            Method::D2 { .. } => "d2",
        };
        if let Some(values) = cache.get(kind, &key).and_then(|b| bytes_to_f64s(&b)) {
            return Ok(match self {
                Method::D2 { .. } => {
                    Description::D2(descriptors::D2Descriptor { distances: values })
                }
            });
        }
        let (description, values) = match self {
            Method::D2 { params, .. } => {
                let d = descriptors::d2_describe(&shape.mesh, params)
                    .map_err(|e| anyhow!("{}: {e}", shape.name))?;
                let values = d.distances.clone();
                (Description::D2(d), values)
            }
        };
        cache.put(kind, &key, &f64s_to_bytes(&values))?;
        Ok(description)
    }

    /// The distance from one description to another.
    pub fn compare(&self, a: &Description, b: &Description) -> Result<f64> {
        match (self, a, b) {
            (Method::D2 { params, .. }, Description::D2(a), Description::D2(b)) => {
                Ok(descriptors::d2_distance(a, b, params)?)
            }
        }
    }
}
