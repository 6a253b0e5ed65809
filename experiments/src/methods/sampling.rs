//! The sampling keys every method shares: `sampling` (the rule), `n_samples` (how many points)
//! and `geodesic` (the solver of farthest-point rules), and the per-shape farthest-point samples,
//! cached once for every method that asks for the same ones.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};

use crate::codec::{Decoder, Encoder};
use crate::dataset::Shape;
use crate::store::{Cache, sha256_hex};

/// How a method takes its points from a surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SamplingRule {
    /// Points drawn at random, uniformly by area.
    Area,
    /// Farthest-point samples by geodesic distance (the paper's "uniform subsampling based on
    /// farthest point sampling", section 5.3).
    FarthestPoint,
    /// The full-resolution mesh itself.
    FullMesh,
    /// The sample mesh of farthest-point samples (their Voronoi dual with triangles).
    SampleMesh,
}

impl SamplingRule {
    fn name(self) -> &'static str {
        match self {
            SamplingRule::Area => "area",
            SamplingRule::FarthestPoint => "farthest-point",
            SamplingRule::FullMesh => "full-mesh",
            SamplingRule::SampleMesh => "sample-mesh",
        }
    }
}

/// A resolved sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// `n_samples` points drawn uniformly by area.
    Area(usize),
    /// Farthest-point samples.
    FarthestPoint(geodesic::FarthestPointParams),
    /// The full mesh.
    FullMesh,
    /// The sample mesh of farthest-point samples.
    SampleMesh(geodesic::FarthestPointParams),
}

/// The three keys as a config gives them: one definition for every method's entry. An entry is
/// read in two parts, these keys and the method's own (`methods::parse_entry`), since serde's
/// `flatten` cannot be combined with `deny_unknown_fields`, which names a mistyped key.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingKeys {
    /// `sampling`: the rule (each method says which it takes, and its default).
    #[serde(rename = "sampling", skip_serializing_if = "Option::is_none")]
    pub rule: Option<SamplingRule>,
    /// `n_samples`: points per shape.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n_samples: Option<usize>,
    /// `geodesic`: the solver of farthest-point rules.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geodesic: Option<geodesic::GeodesicMethod>,
}

impl SamplingKeys {
    /// The keys' names in an entry.
    pub const NAMES: [&'static str; 3] = ["sampling", "n_samples", "geodesic"];

    /// Farthest-point samples, for a method that takes that rule only.
    pub fn farthest_point(self, default_n: usize) -> Result<geodesic::FarthestPointParams> {
        match Sampling::from_keys(self, &[SamplingRule::FarthestPoint], Some(default_n))? {
            Sampling::FarthestPoint(params) => Ok(params),
            other => bail!("farthest-point sampling gave {other:?}"),
        }
    }

    /// A sample mesh of farthest-point samples, for a method that takes that rule only.
    pub fn sample_mesh(self, default_n: usize) -> Result<geodesic::FarthestPointParams> {
        match Sampling::from_keys(self, &[SamplingRule::SampleMesh], Some(default_n))? {
            Sampling::SampleMesh(params) => Ok(params),
            other => bail!("sample-mesh sampling gave {other:?}"),
        }
    }
}

impl Sampling {
    /// The sampling the keys ask for. `allowed` are the rules the method takes (the first is
    /// the default); `default_n` is the method's default count (`None`: the key is required).
    pub fn from_keys(
        keys: SamplingKeys,
        allowed: &[SamplingRule],
        default_n: Option<usize>,
    ) -> Result<Self> {
        let rule = keys.rule.unwrap_or(allowed[0]);
        if !allowed.contains(&rule) {
            let names: Vec<String> = allowed
                .iter()
                .map(|r| format!("\"{}\"", r.name()))
                .collect();
            bail!(
                "sampling = \"{}\": this method takes {}",
                rule.name(),
                names.join(" or ")
            );
        }
        let uses_geodesics = matches!(rule, SamplingRule::FarthestPoint | SamplingRule::SampleMesh);
        if keys.geodesic.is_some() && !uses_geodesics {
            bail!(
                "geodesic applies only with sampling = \"farthest-point\" or \"sample-mesh\", not \"{}\"",
                rule.name()
            );
        }
        if rule == SamplingRule::FullMesh {
            if keys.n_samples.is_some() {
                bail!(
                    "n_samples applies only with a sampling rule that samples, not \"full-mesh\""
                );
            }
            return Ok(Sampling::FullMesh);
        }
        let Some(n_samples) = keys.n_samples.or(default_n) else {
            bail!("sampling = \"{}\" needs n_samples", rule.name());
        };
        if n_samples < 2 {
            bail!("n_samples = {n_samples}: at least 2 are needed");
        }
        let fps = geodesic::FarthestPointParams {
            n_samples,
            geodesic: keys.geodesic.unwrap_or_default(),
            ..geodesic::FarthestPointParams::default()
        };
        Ok(match rule {
            SamplingRule::Area => Sampling::Area(n_samples),
            SamplingRule::FarthestPoint => Sampling::FarthestPoint(fps),
            SamplingRule::SampleMesh => Sampling::SampleMesh(fps),
            SamplingRule::FullMesh => unreachable!("handled above"),
        })
    }

    /// The keys with every default written out.
    pub fn keys(&self) -> SamplingKeys {
        let geodesic = |p: &geodesic::FarthestPointParams| Some(p.geodesic);
        match self {
            Sampling::Area(n) => SamplingKeys {
                rule: Some(SamplingRule::Area),
                n_samples: Some(*n),
                geodesic: None,
            },
            Sampling::FarthestPoint(p) => SamplingKeys {
                rule: Some(SamplingRule::FarthestPoint),
                n_samples: Some(p.n_samples),
                geodesic: geodesic(p),
            },
            Sampling::FullMesh => SamplingKeys {
                rule: Some(SamplingRule::FullMesh),
                n_samples: None,
                geodesic: None,
            },
            Sampling::SampleMesh(p) => SamplingKeys {
                rule: Some(SamplingRule::SampleMesh),
                n_samples: Some(p.n_samples),
                geodesic: geodesic(p),
            },
        }
    }
}

/// The farthest-point sample vertices of a shape, every component sampled by its share of the
/// area ([`geodesic::FarthestPointParams::sample_every_component`]), from the cache where they
/// are there; shared by every method that asks for the same `params`. For methods that compare
/// points in space (ICP, D2): a shape of several components is seen whole.
pub fn farthest_points(
    shape: &Shape,
    params: &geodesic::FarthestPointParams,
    cache: &Cache,
) -> Result<Vec<usize>> {
    let key = sha256_hex(format!("{}|{}", shape.hash, params.every_component_key()).as_bytes());
    let n_vertices = shape.mesh.n_vertices();
    let cached = cache.get("farthest-point", &key, |bytes| {
        let mut input = Decoder::new(bytes);
        let samples = input.usizes()?;
        let sound = !samples.is_empty() && samples.iter().all(|&v| v < n_vertices);
        input.finish(samples).filter(|_| sound)
    });
    if let Some(samples) = cached {
        return Ok(samples);
    }
    let samples = params.sample_every_component(&shape.mesh);
    let mut out = Encoder::new();
    out.usizes(&samples);
    cache.put("farthest-point", &key, &out.finish())?;
    Ok(samples)
}

/// A shape's sample mesh with the geodesic distances between its samples on the full surface:
/// the per-shape work of GMDS (and of any method that embeds into a sampled surface). Methods
/// that describe shapes by it share one cache entry per shape and sampling: their cache kind is
/// [`SAMPLED_SURFACE_KIND`] and their key [`sampled_surface_key`].
#[derive(Debug, Clone)]
pub struct SampledSurface {
    /// The full-mesh vertex of each sample, in farthest-point order.
    pub samples: Vec<usize>,
    /// Sample positions.
    pub positions: Vec<[f64; 3]>,
    /// The sample mesh's triangles.
    pub triangles: Vec<[u32; 3]>,
    /// The sample graph's edges.
    pub edges: Vec<[u32; 2]>,
    /// `n × n` geodesic distances between the samples (mesh units).
    pub distances: ndarray::Array2<f64>,
}

/// The cache kind of [`SampledSurface`] descriptions.
pub const SAMPLED_SURFACE_KIND: &str = "sampled-surface";

/// Where the distances between a shape's samples are measured (`distances_on`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DistancesOn {
    /// On the full-resolution surface, by the `geodesic` solver (the default). These are the
    /// shape's own geodesics, whatever its sampling: two meshings of one shape give the same
    /// model up to the solver's error, and on a unit sphere they are within a fraction of the
    /// sample mesh's error of great circles (`crates/geodesic/tests/sample_mesh_distances.rs`).
    #[default]
    Surface,
    /// On the sample mesh X̂ itself, the paper's discretisation (section 4): the `geodesic`
    /// solver on its triangles, joined across welds by the sample graph's edges
    /// ([`geodesic::sample_mesh_distances`]). Coarser: an inscribed polyhedron of `n_samples`
    /// vertices.
    SampleMesh,
}

/// The cache key of a [`SampledSurface`] (besides the shape). The surface's key is that of
/// before `distances_on` existed, so its entries stay valid.
pub fn sampled_surface_key(params: &geodesic::FarthestPointParams, on: DistancesOn) -> String {
    match on {
        DistancesOn::Surface => format!("sampled-surface v1 {}", params.sample_mesh_key()),
        DistancesOn::SampleMesh => format!(
            "sampled-surface v1 distances-on=sample-mesh {}",
            params.sample_mesh_key()
        ),
    }
}

/// The [`SampledSurface`] of `params` with its distances on the full surface for `shape`, if a
/// method of the same sampling has cached it (GMDS does), read back as
/// [`describe_all`](super::describe_all) writes it.
pub fn cached_sampled_surface(
    shape: &Shape,
    params: &geodesic::FarthestPointParams,
    cache: &Cache,
) -> Option<SampledSurface> {
    let key = sha256_hex(
        format!(
            "{}|{}",
            shape.hash,
            sampled_surface_key(params, DistancesOn::Surface)
        )
        .as_bytes(),
    );
    cache.get(SAMPLED_SURFACE_KIND, &key, |bytes| {
        let mut input = Decoder::new(bytes);
        let surface = SampledSurface::decode(&mut input)?;
        input.finish(surface)
    })
}

impl SampledSurface {
    /// The sample mesh of `params` and its distance matrix, by `params.geodesic` where `on`
    /// says. An error only on the sample mesh, when it is not a mesh or not connected.
    pub fn new(
        shape: &Shape,
        params: &geodesic::FarthestPointParams,
        on: DistancesOn,
    ) -> Result<Self> {
        Self::of_mesh_on(&shape.mesh, params, on)
    }

    /// As [`SampledSurface::new`], for a mesh.
    pub fn of_mesh_on(
        mesh: &mesh::Mesh,
        params: &geodesic::FarthestPointParams,
        on: DistancesOn,
    ) -> Result<Self> {
        match on {
            DistancesOn::Surface => Ok(Self::of_mesh(mesh, params)),
            DistancesOn::SampleMesh => {
                let sample_mesh = params.sample_mesh(mesh);
                let distances = geodesic::sample_mesh_distances(&sample_mesh, params.geodesic)
                    .map_err(|e| {
                        anyhow::anyhow!(
                            "{e} (distances_on = \"sample-mesh\"; \"surface\" measures them on the full mesh)"
                        )
                    })?;
                Ok(Self::of_parts(sample_mesh, distances))
            }
        }
    }

    /// The sample mesh of `params` and its distance matrix, by `params.geodesic` on the full
    /// mesh.
    pub fn of_mesh(mesh: &mesh::Mesh, params: &geodesic::FarthestPointParams) -> Self {
        let sample_mesh = params.sample_mesh(mesh);
        let solver = params.geodesic.solver(mesh);
        let distances = geodesic::sample_distance_matrix(solver.as_ref(), &sample_mesh.samples);
        Self::of_parts(sample_mesh, distances)
    }

    fn of_parts(sample_mesh: geodesic::SampleMesh, distances: geodesic::SampleDistances) -> Self {
        Self {
            samples: sample_mesh.samples,
            positions: sample_mesh.positions,
            triangles: sample_mesh.triangles,
            edges: sample_mesh.edges,
            distances: distances.values,
        }
    }

    /// Writes a surface for the cache from its parts (methods keep them in their own types).
    pub fn encode_parts(
        samples: &[usize],
        positions: &[[f64; 3]],
        triangles: &[[u32; 3]],
        edges: &[[u32; 2]],
        distances: ndarray::ArrayView2<f64>,
        out: &mut Encoder,
    ) {
        let triangles: Vec<usize> = triangles.iter().flatten().map(|&v| v as usize).collect();
        let edges: Vec<usize> = edges.iter().flatten().map(|&v| v as usize).collect();
        let values: Vec<f64> = distances.iter().copied().collect();
        out.usizes(samples)
            .points(positions)
            .usizes(&triangles)
            .usizes(&edges)
            .f64s(&values);
    }

    /// Reads a cached surface; `None` unless it is whole and consistent.
    pub fn decode(input: &mut Decoder) -> Option<Self> {
        let samples = input.usizes()?;
        let positions = input.points()?;
        let triangles = input.usizes()?;
        let edges = input.usizes()?;
        let values = input.f64s()?;
        let n = samples.len();
        let sound = n > 0
            && positions.len() == n
            && triangles.len() % 3 == 0
            && edges.len() % 2 == 0
            && triangles.iter().chain(&edges).all(|&v| v < n)
            && values.len() == n * n
            && values.iter().all(|d| d.is_finite() && *d >= 0.0);
        if !sound {
            return None;
        }
        let triangles = triangles
            .chunks(3)
            .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
            .collect();
        let edges = edges
            .chunks(2)
            .map(|e| [e[0] as u32, e[1] as u32])
            .collect();
        Some(Self {
            samples,
            positions,
            triangles,
            edges,
            distances: ndarray::Array2::from_shape_vec((n, n), values).ok()?,
        })
    }
}
