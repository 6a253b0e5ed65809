//! The runner's methods on shapes in memory, for front ends other than the command line (the
//! Python bindings in `python/`).
//!
//! Everything goes through the same code as `tisim run`: a method is built from a config's
//! `[[methods]]` entry (the same keys, defaults and errors), a shape is preprocessed as by the
//! `[preprocess]` table, and a pair is compared by the runner's describe and compare stages on a
//! two-shape data set. So a pair gives the numbers it gives in a run of a config, and a
//! [`Session`] on a cache folder shares that folder's descriptions and records with `tisim run`.

use std::any::Any;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{Context, Result, anyhow, bail};
use serde::Deserialize;

use crate::config::{MethodConfig, PreprocessConfig};
use crate::dataset::Shape as DataShape;
use crate::methods::{self, Plan, RunContext, Work};
pub use crate::methods::{
    DistancesOn, GmdsRecord, GmdsShape, IcpRecord, JointPoint, JointRecord, Morph, SampledSurface,
};
use crate::pairwise::Scalar;
use crate::progress::Progress;
use crate::store::Cache;

/// A shape as the runner holds it: repaired and scaled as a `[preprocess]` table says.
#[derive(Clone)]
pub struct Shape(DataShape);

impl Shape {
    /// A shape from vertex positions and triangles (vertex indices), repaired and scaled as
    /// `preprocess` (the keys of a config's `[preprocess]` table) says, as a file of the data
    /// set would be.
    pub fn new(
        name: &str,
        positions: Vec<[f64; 3]>,
        triangles: &[[u32; 3]],
        preprocess: &toml::Table,
    ) -> Result<Self> {
        let preprocess = parse_preprocess(preprocess)?;
        let mut soup = mesh::PolygonSoup::new();
        soup.positions = positions;
        for t in triangles {
            soup.push_face(t);
        }
        let at = mesh::Location::file(name);
        Ok(Self(crate::dataset::from_soup(
            name,
            soup,
            &preprocess,
            &at,
        )?))
    }

    /// A shape read from a mesh file (OFF, OBJ or PLY), repaired and scaled as `preprocess`
    /// says; named by the file's stem.
    pub fn read(path: &Path, preprocess: &toml::Table) -> Result<Self> {
        let preprocess = parse_preprocess(preprocess)?;
        let soup = mesh::io::read_polygons(path)?;
        let at = mesh::Location::file(path);
        let name = path.file_stem().map_or_else(
            || path.display().to_string(),
            |s| s.to_string_lossy().into(),
        );
        Ok(Self(crate::dataset::from_soup(
            &name,
            soup,
            &preprocess,
            &at,
        )?))
    }

    /// The preprocessed mesh.
    pub fn mesh(&self) -> &mesh::Mesh {
        &self.0.mesh
    }

    /// The name (in error messages).
    pub fn name(&self) -> &str {
        &self.0.name
    }

    /// Its connected components.
    pub fn n_components(&self) -> usize {
        self.0.n_components
    }

    /// The scale factor the preprocessing applied.
    pub fn scale_factor(&self) -> f64 {
        self.0.scale_factor
    }

    /// The repairs made, as text.
    pub fn repairs(&self) -> &str {
        &self.0.repairs
    }
}

/// Checks the keys of a `[preprocess]` table (`scale`, `components`, `decimate`), naming a bad
/// one.
pub fn check_preprocess(keys: &toml::Table) -> Result<()> {
    parse_preprocess(keys).map(|_| ())
}

fn parse_preprocess(keys: &toml::Table) -> Result<PreprocessConfig> {
    PreprocessConfig::deserialize(toml::Value::Table(keys.clone())).map_err(|e| anyhow!("{e}"))
}

/// A method of the runner's vocabulary: a config's `[[methods]]` entry.
#[derive(Debug, Clone)]
pub struct MethodEntry {
    /// `kind` ("gmds", "icp", "joint", "shape-dna", "d2").
    pub kind: String,
    /// `name`: how a joint method's `init` names this one (default: the kind).
    pub name: Option<String>,
    /// Every other key.
    pub keys: toml::Table,
}

impl MethodEntry {
    fn config(&self) -> MethodConfig {
        MethodConfig {
            kind: self.kind.clone(),
            name: self.name.clone(),
            keys: self.keys.clone(),
            sweep: None,
        }
    }

    fn label(&self) -> String {
        self.name.clone().unwrap_or_else(|| self.kind.clone())
    }
}

/// A pair's record, as the method keeps it.
#[derive(Debug, Clone)]
pub enum PairRecord {
    /// Shape-DNA and D2: the distance.
    Scalar(f64),
    /// ICP: the motion and the distances.
    Icp(IcpRecord),
    /// GMDS: the distance, both embeddings and their stresses.
    Gmds(GmdsRecord),
    /// The joint distance: the frontier (normalised terms per λ).
    Joint(JointRecord),
}

/// Where methods keep what they compute: in memory for the session's life, or in a cache
/// folder (shared with `tisim run` on the same folder, and kept across processes).
pub struct Session {
    cache: Cache,
    seed: u64,
    /// Descriptions decoded already, by method and shape, for what reads a description
    /// besides the runner's stages (`embedded_points`): decoding a 1000-sample model (its
    /// distance matrix) costs a tenth of a GMDS pair.
    decoded: Arc<Mutex<HashMap<String, Arc<dyn Any + Send + Sync>>>>,
}

/// Work folders of calls under way in this process (for checkpoints, which a call of two
/// shapes never resumes).
static CALLS: AtomicUsize = AtomicUsize::new(0);

impl Session {
    /// A session that keeps descriptions and records in memory; `seed` is a config's `seed`.
    pub fn in_memory(seed: u64) -> Self {
        Self {
            cache: Cache::in_memory(),
            seed,
            decoded: Arc::default(),
        }
    }

    /// A session on the cache folder `folder` (a results folder's `cache/`).
    pub fn on_disk(folder: PathBuf, seed: u64) -> Self {
        Self {
            cache: Cache::new(folder),
            seed,
            decoded: Arc::default(),
        }
    }

    /// A session holding what this one holds now: for one in memory a copy, which goes its
    /// own way from here (so a pair can be computed again from the same prepared shapes); for
    /// one on disk the same folder.
    pub fn snapshot(&self) -> Self {
        Self {
            cache: self.cache.snapshot(),
            seed: self.seed,
            decoded: self.decoded.clone(),
        }
    }

    /// Builds `entries` as a config's methods: the first is the method asked for, the others
    /// those it needs. A bad key fails here, named with its method.
    fn plan(&self, entries: &[MethodEntry]) -> Result<Plan> {
        for entry in entries {
            let registration = methods::registry()
                .into_iter()
                .find(|r| r.kind == entry.kind)
                .ok_or_else(|| {
                    let kinds: Vec<&str> = methods::registry().iter().map(|r| r.kind).collect();
                    anyhow!(
                        "unknown method kind '{}' (tisim has {})",
                        entry.kind,
                        kinds.join(", ")
                    )
                })?;
            (registration.parse)(&entry.label(), &entry.keys, self.seed)
                .with_context(|| entry.label())?;
        }
        let configs: Vec<MethodConfig> = entries.iter().map(MethodEntry::config).collect();
        methods::build(&configs, self.seed)
    }

    /// Checks `entries` (a method and those it needs) as a config's methods, naming a bad key
    /// or value.
    pub fn check(&self, entries: &[MethodEntry]) -> Result<()> {
        self.plan(entries).map(|_| ())
    }

    /// The method's description of `shape` (its prepared form), from the session's cache
    /// where it is there.
    pub fn describe(
        &self,
        entry: &MethodEntry,
        shape: &Shape,
    ) -> Result<Box<dyn Any + Send + Sync>> {
        let plan = self.plan(std::slice::from_ref(entry))?;
        let method = &plan.methods[0];
        method
            .description(&shape.0, &self.cache)
            .with_context(|| format!("{}: {}", method.name(), shape.name()))
    }

    /// Describes `shape` for `entries` (a method and those it needs) so that later
    /// comparisons read it from the session's cache.
    pub fn prepare(&self, entries: &[MethodEntry], shape: &Shape) -> Result<()> {
        let plan = self.plan(entries)?;
        for method in &plan.methods {
            method
                .description(&shape.0, &self.cache)
                .with_context(|| format!("{}: {}", method.name(), shape.name()))?;
        }
        Ok(())
    }

    /// Runs `work` on the data set (probe, model) with a fresh work folder.
    fn on_pair<T>(
        &self,
        probe: &Shape,
        model: &Shape,
        work: impl FnOnce(&RunContext) -> Result<T>,
    ) -> Result<T> {
        if probe.0.hash == model.0.hash {
            bail!(
                "{} and {} are the same mesh: compare two shapes",
                probe.name(),
                model.name()
            );
        }
        let shapes = [probe.0.clone(), model.0.clone()];
        let out = std::env::temp_dir().join(format!(
            "tisim-api-{}-{}",
            std::process::id(),
            CALLS.fetch_add(1, Ordering::Relaxed)
        ));
        let progress = Progress::new(true);
        let context = RunContext {
            shapes: &shapes,
            cache: &self.cache,
            out: &out,
            progress: &progress,
            work: Work::Whole,
        };
        let result = work(&context);
        let _ = std::fs::remove_dir_all(&out);
        result
    }

    /// The record of (probe, model) by `entries[0]`, after the methods it needs
    /// (`entries[1..]`).
    pub fn compare(
        &self,
        entries: &[MethodEntry],
        probe: &Shape,
        model: &Shape,
    ) -> Result<PairRecord> {
        let plan = self.plan(entries)?;
        self.on_pair(probe, model, |context| {
            let (outcomes, _) = methods::run_all(&plan, context);
            let mut outcomes = outcomes.into_iter();
            let computed = outcomes.next().expect("one outcome per method")?;
            let record = record_of::<GmdsRecord>(&computed, PairRecord::Gmds)
                .or_else(|| record_of::<IcpRecord>(&computed, PairRecord::Icp))
                .or_else(|| record_of::<JointRecord>(&computed, PairRecord::Joint))
                .or_else(|| record_of::<Scalar>(&computed, |s| PairRecord::Scalar(s.value)))
                .ok_or_else(|| anyhow!("{}: records of an unknown type", plan.methods[0].name()))?;
            Ok(record)
        })
    }

    /// The frontier of (probe, model) by the joint method `entries[0]` with the deformed probe
    /// at every λ, after the methods its `init` names (`entries[1..]`), as `tisim pareto`
    /// sweeps it.
    pub fn frontier(&self, entries: &[MethodEntry], probe: &Shape, model: &Shape) -> Result<Morph> {
        let joint_plan = self.plan(entries)?;
        let needs_plan = methods::build(
            &entries[1..]
                .iter()
                .map(MethodEntry::config)
                .collect::<Vec<_>>(),
            self.seed,
        )?;
        let joint = joint_plan.methods[0].frontiers().ok_or_else(|| {
            anyhow!(
                "{} sweeps no frontier (kind \"joint\" does)",
                entries[0].kind
            )
        })?;
        self.on_pair(probe, model, |context| {
            let (outcomes, inputs) = methods::run_all(&needs_plan, context);
            for (m, outcome) in needs_plan.methods.iter().zip(outcomes) {
                outcome
                    .with_context(|| format!("{} (a start of {})", m.name(), entries[0].label()))?;
            }
            let mut morphs = joint.frontiers(context, &inputs, &[(0, 1)])?;
            Ok(morphs.remove(0))
        })
    }

    /// Where a GMDS embedding into `model` put its points, by the method `entry` (whose
    /// description of `model` the comparison used).
    pub fn embedded_points(
        &self,
        entry: &MethodEntry,
        model: &Shape,
        embedding: &gmds::Embedding,
    ) -> Result<Vec<[f64; 3]>> {
        let key = format!("{}|{:?}|{}", entry.kind, entry.keys, model.0.hash);
        let known = self
            .decoded
            .lock()
            .expect("not poisoned")
            .get(&key)
            .cloned();
        let description = match known {
            Some(d) => d,
            None => {
                let d: Arc<dyn Any + Send + Sync> = Arc::from(self.describe(entry, model)?);
                self.decoded
                    .lock()
                    .expect("not poisoned")
                    .insert(key, d.clone());
                d
            }
        };
        let shape = description
            .downcast_ref::<GmdsShape>()
            .ok_or_else(|| anyhow!("kind \"{}\" makes no GMDS model", entry.kind))?;
        Ok(embedding
            .points
            .iter()
            .map(|&p| shape.model().position(p))
            .collect())
    }

    /// The resolved keys of `entries[0]` (every default written out), as a run's
    /// `config.toml` gives them; `entries[1..]` are the methods it needs.
    pub fn resolved(&self, entries: &[MethodEntry]) -> Result<toml::Table> {
        let plan = self.plan(entries)?;
        Ok(plan.methods[0].resolved())
    }
}

/// Every scalarisation of a frontier of the joint method whose resolved keys are `resolved`:
/// the λ-norm at its `scalar_lambda` (default 1) where that λ was swept (elsewhere it would be
/// an upper bound), the area, the equal point, d_ext at its `epsilon` (default 10⁻⁵) and the
/// distance to utopia.
pub fn scalarizations(
    resolved: &toml::Table,
    frontier: &::joint::Frontier,
) -> Vec<(&'static str, f64)> {
    let number = |key: &str| {
        resolved
            .get(key)
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
    };
    let lambda = number("scalar_lambda").unwrap_or(methods::SCALAR_LAMBDA);
    let lambdas: Vec<f64> = frontier.points.iter().map(|p| p.lambda).collect();
    let mut values = Vec::new();
    if methods::is_swept(&lambdas, lambda) {
        values.push((
            "lambda-norm",
            ::joint::Scalarization::LambdaNorm(lambda).value(frontier),
        ));
    }
    let epsilon = number("epsilon").unwrap_or(methods::EPSILON);
    for (name, s) in [
        ("area", ::joint::Scalarization::Area),
        ("equal", ::joint::Scalarization::Equal),
        (
            "fixed-intrinsic",
            ::joint::Scalarization::FixedIntrinsic(epsilon),
        ),
        ("utopia", ::joint::Scalarization::Utopia),
    ] {
        values.push((name, s.value(frontier)));
    }
    values
}

/// The record of pair (0, 1), if the method keeps records of type `R`.
fn record_of<R: crate::pairwise::Record>(
    computed: &methods::Computed,
    wrap: impl Fn(R) -> PairRecord,
) -> Option<PairRecord> {
    let records = computed.records_of::<R>()?;
    Some(wrap(records.get(0, 1)?.into_owned()))
}

/// The sample mesh of `n_samples` farthest-point samples and their geodesic distances
/// measured where `on` says, as every method on a sample mesh (GMDS, the joint distance) makes
/// it.
pub fn sampled_surface(
    mesh: &mesh::Mesh,
    params: &geodesic::FarthestPointParams,
    on: DistancesOn,
) -> Result<SampledSurface> {
    SampledSurface::of_mesh_on(mesh, params, on)
}

/// Runs a config as `tisim run CONFIG --results RESULTS` does, and returns the results folder.
pub fn run(config: &Path, results: &Path, data_dir: Option<PathBuf>) -> Result<PathBuf> {
    crate::run::run(
        config,
        &crate::run::RunOptions {
            results_root: results.to_path_buf(),
            data_dir,
            quiet: true,
            merge_of: None,
        },
    )
}
