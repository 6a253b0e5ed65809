//! The methods the runner knows, one module each, in two phases: describe every shape once
//! (cached on disk), then compare descriptions pairwise into per-pair records (checkpointed while
//! they run, cached when done).
//!
//! A method module owns its TOML keys (a `Keys` struct, so serde names a bad key), their checks
//! and error messages, the conversion to its library's parameter struct (defaults from the
//! library's `Params::default()`), its cache keys and the encoding of its descriptions and
//! records; it implements [`Method`] and registers a parser in [`registry`]. Everything else (the
//! cache, checkpoints, dependency order, outputs) is the runner's, through [`Configured`].

mod d2;
#[cfg(test)]
mod echo;
mod gmds;
mod icp;
mod joint;
mod sampling;
mod shape_dna;

pub use gmds::{GmdsRecord, GmdsShape};
pub use icp::IcpRecord;
pub(crate) use joint::{EPSILON, SCALAR_LAMBDA, is_swept};
pub use joint::{JointPoint, JointRecord};
pub use sampling::{DistancesOn, SampledSurface};

use std::any::Any;
use std::collections::hash_map::Entry;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use ndarray::Array2;
use rayon::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::codec::{Decoder, Encoder};
use crate::config::{Config, MethodConfig};
use crate::cost::{Cost, DESCRIBE_COSTS, PAIR_COSTS};
use crate::dataset::Shape;
use crate::pair_library;
use crate::pairwise::{self, PairRecords, Pairs, Record, pairwise};
use crate::progress::Progress;
use crate::shard::{self, Shard};
use crate::store::{Cache, sha256_hex};

/// A method as its module implements it: typed descriptions and records.
pub trait Method: Send + Sync + 'static {
    /// What `describe` makes of one shape.
    type Description: Send + Sync + 'static;
    /// What `compare` keeps of one pair.
    type Record: Record;

    /// The label in outputs (the config's `name`).
    fn name(&self) -> &str;
    /// The config's `kind`.
    fn kind(&self) -> &'static str;
    /// Every parameter key with its value, defaults written out (for the resolved config).
    fn resolved(&self) -> toml::Table;
    /// The cache folder of its descriptions.
    fn cache_kind(&self) -> &'static str;
    /// Everything a description depends on besides the shape, as text (part of its cache key).
    fn describe_key(&self) -> String;
    /// Everything a comparison depends on besides the two descriptions and the needed methods'
    /// records, as text (part of the key of the pair records).
    fn compare_key(&self) -> String;
    /// Whether d(i, j) = d(j, i) by construction (then only i < j is computed).
    fn is_symmetric(&self) -> bool;
    /// How the directed matrix is made symmetric.
    fn symmetrization(&self) -> eval::Symmetrization;
    /// The distance of a pair from its record (by default the record's own): a method whose
    /// records serve several distances (the joint distance's frontier and its scalarisations)
    /// computes it here, and leaves what only this step depends on out of `compare_key`, so
    /// that configs differing in it share the records.
    fn distance(&self, record: &Self::Record) -> f64 {
        record.distance()
    }
    /// Other methods of the config whose records this one reads.
    fn needs(&self) -> Vec<Need> {
        Vec::new()
    }
    /// The pairs' frontiers, for a method that sweeps one per pair (`tisim pareto`).
    fn frontiers(&self) -> Option<&dyn Frontiers> {
        None
    }
    /// Checks a method this one needs, of kind `kind`, by its keys with defaults written out:
    /// at build, before any work (the joint distance refuses a GMDS start of other samples).
    fn check_need(&self, _need: &Need, _kind: &str, _theirs: &toml::Table) -> Result<()> {
        Ok(())
    }
    /// Describes one shape (the runner caches the result).
    fn describe(&self, shape: &Shape, cache: &Cache) -> Result<Self::Description>;
    /// A description's bytes.
    fn encode_description(&self, description: &Self::Description, out: &mut Encoder);
    /// Reads a description; `None` for bytes that are not one.
    fn decode_description(&self, input: &mut Decoder) -> Option<Self::Description>;
    /// Compares shape `pair.0` (the probe) with shape `pair.1` (the model).
    fn compare(
        &self,
        a: &Self::Description,
        b: &Self::Description,
        pair: (usize, usize),
        inputs: &Inputs,
    ) -> Result<Self::Record>;
}

/// A method's dependency on another method of the same config.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Need {
    /// The key that names it (for example `init`).
    pub key: &'static str,
    /// The other method's name.
    pub method: String,
    /// The kinds whose records this method can read.
    pub kinds: &'static [&'static str],
}

/// The records of the methods a method needs, by name.
#[derive(Default)]
pub struct Inputs {
    done: HashMap<String, Finished>,
}

/// What later methods see of a finished one.
#[derive(Clone)]
struct Finished {
    run_key: String,
    pair_identity: String,
    records: Arc<dyn Any + Send + Sync>,
}

impl Inputs {
    /// The records of the method called `name`, as the type its module keeps.
    pub fn records<R: Record>(&self, name: &str) -> Result<&PairRecords<R>> {
        let finished = self
            .done
            .get(name)
            .ok_or_else(|| anyhow!("method '{name}' has not run"))?;
        finished
            .records
            .downcast_ref::<PairRecords<R>>()
            .ok_or_else(|| anyhow!("method '{name}' keeps records of another type"))
    }

    fn add(&mut self, method: &dyn Configured, computed: &Computed) {
        self.done.insert(
            method.name().to_string(),
            Finished {
                run_key: computed.run_key.clone(),
                pair_identity: computed.pair_identity.clone(),
                records: computed.records.clone(),
            },
        );
    }
}

/// What a run does with each method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Work {
    /// Everything: describe every shape and compute every pair not in the cache.
    Whole,
    /// Describe the shapes a shard owns, nothing else (a sharded run's first stage).
    Describe(Shard),
    /// Compute the pairs a shard owns (describing every shape not in the cache) and keep them
    /// as that shard's records.
    Shard(Shard),
    /// As [`Work::Whole`], but a pair missing from the cache is an error that names the shards
    /// of this count that should have computed it (the merge of a sharded run).
    Merge(usize),
    /// Only count what the cache holds (`tisim status`).
    Status,
}

/// Where a method runs.
pub struct RunContext<'a> {
    /// The shapes, in matrix order.
    pub shapes: &'a [Shape],
    /// The cache.
    pub cache: &'a Cache,
    /// The results folder (`partial/` checkpoints go there).
    pub out: &'a Path,
    /// The progress display.
    pub progress: &'a Progress,
    /// What to do.
    pub work: Work,
}

/// How a method's pairs were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct PairCounts {
    /// Pairs the method compares.
    pub total: usize,
    /// Computed by this run.
    pub computed: usize,
    /// Read back from the checkpoint of an interrupted run.
    pub resumed: usize,
    /// Taken from the cache of a finished run of these shapes.
    pub from_cache: usize,
    /// Taken from finished runs of other shape sets that share the pair (`pair_library`).
    pub from_other_sets: usize,
    /// Taken from the records of finished shards of this run (`tisim run --shard`).
    pub from_shards: usize,
}

/// A method's finished work.
pub struct Computed {
    /// d(i, j) from shape i to shape j, zero on the diagonal.
    pub directed: Array2<f64>,
    /// The per-pair records (`PairRecords` of the method's record type).
    records: Arc<dyn Any + Send + Sync>,
    /// The key of the records: the method's compare key, the shapes and the needed methods'
    /// keys.
    pub run_key: String,
    /// The method's parameters and those of the methods it needs, without the shapes: what
    /// makes a record of one pair (`pair_library`).
    pub pair_identity: String,
    /// Seconds spent describing shapes.
    pub describe_seconds: f64,
    /// Seconds spent comparing pairs.
    pub compare_seconds: f64,
    /// How the pairs were obtained.
    pub pairs: PairCounts,
    /// Pairs whose solver did not converge.
    pub non_converged: usize,
    /// What describing the shapes cost, where it is known (by whichever run described them).
    pub describe_cost: Cost,
    /// What computing the pairs cost, where it is known (by whichever runs computed them).
    pub pair_cost: Cost,
}

impl PairCounts {
    fn plus(self, other: PairCounts) -> PairCounts {
        PairCounts {
            total: self.total + other.total,
            computed: self.computed + other.computed,
            resumed: self.resumed + other.resumed,
            from_cache: self.from_cache + other.from_cache,
            from_other_sets: self.from_other_sets + other.from_other_sets,
            from_shards: self.from_shards + other.from_shards,
        }
    }
}

impl Computed {
    /// The records, as the type the method keeps (`None` for another type).
    pub(crate) fn records_of<R: Record>(&self) -> Option<&PairRecords<R>> {
        self.records.downcast_ref()
    }

    /// A method's work made of the runs of its parts (a joint method's starts, each cached on
    /// its own): `records` (the parts' merged), `distance` of each, and the parts' keys, times
    /// and pair counts together (so `pairs` counts each pair once per part).
    pub(crate) fn of_parts<R: Record>(
        parts: &[Computed],
        records: PairRecords<R>,
        distance: impl Fn(&R) -> f64,
    ) -> Computed {
        let keys: Vec<&str> = parts.iter().map(|p| p.run_key.as_str()).collect();
        let identities: Vec<&str> = parts.iter().map(|p| p.pair_identity.as_str()).collect();
        Computed {
            directed: records.directed_matrix_by(distance),
            non_converged: records.non_converged(),
            records: Arc::new(records),
            run_key: sha256_hex(format!("parts|{}", keys.join("|")).as_bytes()),
            pair_identity: format!("parts({})", identities.join(";")),
            describe_seconds: parts.iter().map(|p| p.describe_seconds).sum(),
            compare_seconds: parts.iter().map(|p| p.compare_seconds).sum(),
            pairs: parts
                .iter()
                .fold(PairCounts::default(), |sum, p| sum.plus(p.pairs)),
            // The parts describe by the same keys, so their describes are one method's.
            describe_cost: parts
                .first()
                .map(|p| p.describe_cost.clone())
                .unwrap_or_default(),
            pair_cost: parts
                .iter()
                .fold(Cost::default(), |sum, p| sum.plus(&p.pair_cost)),
        }
    }
}

/// A configured method, as the runner drives it.
pub trait Configured: Send + Sync {
    /// The label in outputs.
    fn name(&self) -> &str;
    /// The config's `kind`.
    fn kind(&self) -> &'static str;
    /// The parameters with defaults written out.
    fn resolved(&self) -> toml::Table;
    /// Everything the comparisons depend on, as text (in the manifest).
    fn compare_key(&self) -> String;
    /// Whether only i < j is computed.
    fn is_symmetric(&self) -> bool;
    /// How the directed matrix is made symmetric.
    fn symmetrization(&self) -> eval::Symmetrization;
    /// The methods it needs.
    fn needs(&self) -> Vec<Need>;
    /// Checks a needed method of kind `kind` by its resolved keys.
    fn check_need(&self, need: &Need, kind: &str, theirs: &toml::Table) -> Result<()>;
    /// Describes every shape and compares every pair.
    fn compute(&self, context: &RunContext, inputs: &Inputs) -> Result<Computed>;
    /// The pairs' frontiers, for a method that sweeps one per pair (`tisim pareto`).
    fn frontiers(&self) -> Option<&dyn Frontiers>;
    /// One shape's description (from the cache where it is there, put there otherwise), as
    /// the method's own type (`tisim::api`).
    fn description(&self, shape: &Shape, cache: &Cache) -> Result<Box<dyn Any + Send + Sync>>;
}

/// What a method that sweeps a frontier per pair offers `tisim pareto`.
pub trait Frontiers {
    /// The frontier of each of `pairs` (indices into `context.shapes`) with the deformed probe
    /// at every λ, and each pair's probe triangles and model surface (for drawing the morphs).
    /// `inputs` holds the records of the methods it needs, on the same shapes.
    fn frontiers(
        &self,
        context: &RunContext,
        inputs: &Inputs,
        pairs: &[(usize, usize)],
    ) -> Result<Vec<Morph>>;
}

/// A pair's frontier with what drawing its morph needs.
pub struct Morph {
    /// The frontier, Z at every λ included.
    pub frontier: ::joint::Frontier,
    /// The probe's sample-mesh triangles (over Z's points).
    pub probe_triangles: Vec<[u32; 3]>,
    /// The model's sample points.
    pub model_points: Vec<[f64; 3]>,
    /// The model's sample-mesh triangles.
    pub model_triangles: Vec<[u32; 3]>,
    /// The configured scalar distance of the frontier.
    pub value: f64,
}

impl<M: Method> Configured for M {
    fn name(&self) -> &str {
        Method::name(self)
    }
    fn kind(&self) -> &'static str {
        Method::kind(self)
    }
    fn resolved(&self) -> toml::Table {
        Method::resolved(self)
    }
    fn compare_key(&self) -> String {
        format!("{} {}", self.describe_key(), Method::compare_key(self))
    }
    fn is_symmetric(&self) -> bool {
        Method::is_symmetric(self)
    }
    fn symmetrization(&self) -> eval::Symmetrization {
        Method::symmetrization(self)
    }
    fn needs(&self) -> Vec<Need> {
        Method::needs(self)
    }
    fn check_need(&self, need: &Need, kind: &str, theirs: &toml::Table) -> Result<()> {
        Method::check_need(self, need, kind, theirs)
    }
    fn compute(&self, context: &RunContext, inputs: &Inputs) -> Result<Computed> {
        compute(self, context, inputs)
    }
    fn frontiers(&self) -> Option<&dyn Frontiers> {
        Method::frontiers(self)
    }
    fn description(&self, shape: &Shape, cache: &Cache) -> Result<Box<dyn Any + Send + Sync>> {
        Ok(Box::new(describe_one(self, shape, cache)?))
    }
}

/// The description of every shape (in the describe stage of a shard, of its shapes), from the
/// cache where it is there.
pub(crate) fn describe_all<M: Method>(
    method: &M,
    context: &RunContext,
) -> Result<Vec<M::Description>> {
    let shapes: Vec<&Shape> = match context.work {
        Work::Describe(shard) => context
            .shapes
            .iter()
            .enumerate()
            .filter(|&(s, _)| shard.owns_shape(s))
            .map(|(_, shape)| shape)
            .collect(),
        _ => context.shapes.iter().collect(),
    };
    let stage = context.progress.stage(
        &format!("{} describe", method.name()),
        "describing each shape (read back from the cache where it is there)",
        shapes.len(),
    );
    // Everything the cache holds is read back first, so that the stage's rate and ETA count
    // only the shapes described here: read back among the others, a partly warm cache (49 of
    // the benchmark's 140 GMDS models) made the ETA a third of the time then left.
    let mut descriptions: Vec<Option<M::Description>> = shapes
        .par_iter()
        .map(|shape| read_description(method, shape, context.cache))
        .collect();
    let read_back = descriptions.iter().filter(|d| d.is_some()).count();
    let to_describe: Vec<bool> = descriptions.iter().map(Option::is_none).collect();
    stage.set_length(shapes.len() as u64, read_back as u64);
    let describing = Instant::now();
    let described = descriptions
        .par_iter_mut()
        .zip(shapes.par_iter())
        .filter(|(description, _)| description.is_none())
        .try_for_each(|(slot, shape)| -> Result<()> {
            let description = describe_and_store(method, shape, context.cache)
                .with_context(|| format!("{}: {}", method.name(), shape.name))?;
            *slot = Some(description);
            stage.inc(1);
            Ok(())
        });
    let seconds = describing.elapsed().as_secs_f64();
    stage.finish();
    described?;
    // Each shape described here costs the stage's core-seconds shared evenly.
    let each = Cost::measured(shapes.len() - read_back, seconds).share(1);
    for (shape, _) in shapes.iter().zip(to_describe).filter(|(_, new)| *new) {
        each.write(
            context.cache,
            DESCRIBE_COSTS,
            &description_key(method, shape),
        )?;
    }
    descriptions
        .into_iter()
        .collect::<Option<Vec<_>>>()
        .context("a shape was neither read back nor described")
}

/// One shape's description, from the cache where it is there (and put there otherwise).
fn describe_one<M: Method>(method: &M, shape: &Shape, cache: &Cache) -> Result<M::Description> {
    match read_description(method, shape, cache) {
        Some(description) => Ok(description),
        None => describe_and_store(method, shape, cache),
    }
}

fn description_key<M: Method>(method: &M, shape: &Shape) -> String {
    sha256_hex(format!("{}|{}", shape.hash, method.describe_key()).as_bytes())
}

/// The shape's description if the cache holds a sound one.
fn read_description<M: Method>(method: &M, shape: &Shape, cache: &Cache) -> Option<M::Description> {
    cache.get(
        method.cache_kind(),
        &description_key(method, shape),
        |bytes| {
            let mut input = Decoder::new(bytes);
            let description = method.decode_description(&mut input)?;
            input.finish(description)
        },
    )
}

/// The shape's description, computed and put in the cache.
fn describe_and_store<M: Method>(
    method: &M,
    shape: &Shape,
    cache: &Cache,
) -> Result<M::Description> {
    let description = no_panic(|| method.describe(shape, cache))?;
    let mut out = Encoder::new();
    method.encode_description(&description, &mut out);
    cache.put(
        method.cache_kind(),
        &description_key(method, shape),
        &out.finish(),
    )?;
    Ok(description)
}

fn compute<M: Method>(method: &M, context: &RunContext, inputs: &Inputs) -> Result<Computed> {
    let name = method.name();
    let started = Instant::now();
    let shapes = context.shapes;
    let n = shapes.len();
    let symmetric = method.is_symmetric();
    // The run's key names the shapes; the pair identity does not (see `pair_library`).
    let mut key = format!("{}|", Configured::compare_key(method));
    let mut pair_identity = Configured::compare_key(method);
    for shape in shapes {
        key.push_str(&shape.hash);
        key.push(',');
    }
    for need in method.needs() {
        let finished = inputs
            .done
            .get(&need.method)
            .ok_or_else(|| anyhow!("{name} needs '{}', which has not run", need.method))?;
        key.push_str(&format!("|{}={}", need.key, finished.run_key));
        pair_identity.push_str(&format!("|{}=({})", need.key, finished.pair_identity));
    }
    let run_key = sha256_hex(key.as_bytes());
    let hashes: Vec<String> = shapes.iter().map(|s| s.hash.clone()).collect();
    let total = Pairs::all(n, symmetric).list.len();
    let finish = |records: PairRecords<M::Record>,
                  pairs: PairCounts,
                  describe_seconds: f64,
                  pair_cost: Cost| Computed {
        directed: records.directed_matrix_by(|r| method.distance(r)),
        non_converged: records.non_converged(),
        records: Arc::new(records),
        run_key: run_key.clone(),
        pair_identity: pair_identity.clone(),
        describe_seconds,
        compare_seconds: started.elapsed().as_secs_f64() - describe_seconds,
        pairs,
        // Whichever run described a shape (this one, a shard, a run of another config whose
        // method describes by the same key) kept the cost beside the description.
        describe_cost: shapes.iter().fold(Cost::default(), |sum, shape| {
            let key = description_key(method, shape);
            sum.plus(&Cost::read(context.cache, DESCRIBE_COSTS, &key))
        }),
        pair_cost,
    };
    if let Work::Describe(_) = context.work {
        describe_all(method, context)?;
        let seconds = started.elapsed().as_secs_f64();
        return Ok(finish(
            PairRecords::empty(n, symmetric),
            PairCounts::default(),
            seconds,
            Cost::default(),
        ));
    }
    let cached = context.cache.get("pairs", &run_key, |bytes| {
        PairRecords::<M::Record>::decode(bytes, n, symmetric)
    });
    let shard = match context.work {
        Work::Shard(shard) => Some(shard),
        _ => None,
    };
    let pairs = shard::pairs(n, symmetric, shard);
    if let Some(records) = cached {
        // A shard counts its own pairs only.
        let counts = PairCounts {
            total: pairs.list.len(),
            from_cache: pairs.list.len(),
            ..PairCounts::default()
        };
        // Also for entries read back, so that entries written before the library are indexed.
        pair_library::remember(context.cache, &pair_identity, &run_key, &hashes, symmetric)?;
        let cost = Cost::read(context.cache, PAIR_COSTS, &run_key);
        return Ok(finish(records, counts, 0.0, cost));
    }
    // Each known pair with the key of the entry it comes from, whose cost it carries.
    let (mut known, mut origin) = pair_library::recall::<M::Record>(
        context.cache,
        &pair_identity,
        &run_key,
        &hashes,
        symmetric,
    );
    let n_library = known.len();
    let mut of_shards = HashSet::new();
    for (shard, records) in
        shard::finished_records::<M::Record>(context.cache, &run_key, n, symmetric)
    {
        let entry_key = shard::records_key(&run_key, shard);
        for (pair, record) in records {
            if let Entry::Vacant(entry) = known.entry(pair) {
                entry.insert(record);
                of_shards.insert(pair);
                origin.insert(pair, entry_key.clone());
            }
        }
    }
    match context.work {
        Work::Status => {
            // The shards' checkpoints in the cache, and a plain run's in the results folder.
            let mut checkpoints = context.cache.files("checkpoints", &format!("{run_key}-"));
            checkpoints.push(plain_checkpoint(context.out, name));
            let checkpointed = checkpoints
                .iter()
                .map(|path| pairwise::checkpointed::<M::Record>(path, &run_key, n))
                .sum();
            let counts = PairCounts {
                total,
                from_other_sets: n_library,
                from_shards: of_shards.len(),
                resumed: checkpointed,
                ..PairCounts::default()
            };
            return Ok(finish(
                PairRecords::empty(n, symmetric),
                counts,
                0.0,
                Cost::default(),
            ));
        }
        Work::Merge(count) => {
            let mut unfinished: Vec<usize> = pairs
                .list
                .iter()
                .filter(|pair| !known.contains_key(pair))
                .map(|&(i, j)| Shard::owner(count, n, i, j).index)
                .collect();
            unfinished.sort_unstable();
            unfinished.dedup();
            if !unfinished.is_empty() {
                let missing = pairs.list.iter().filter(|p| !known.contains_key(p)).count();
                return Err(shard::Unfinished {
                    method: name.to_string(),
                    missing,
                    total,
                    count,
                    shards: unfinished,
                }
                .into());
            }
        }
        _ => {}
    }
    // The shapes are described (or their descriptions read back) only if a pair is left to
    // compare: a run or merge whose pairs are all known reads none of them, and a merge that
    // lacks pairs says so before describing anything.
    let describing = Instant::now();
    let descriptions = if pairs.list.iter().any(|pair| !known.contains_key(pair)) {
        describe_all(method, context)?
    } else {
        Vec::new()
    };
    let describe_seconds = describing.elapsed().as_secs_f64();
    let checkpoint = match shard {
        Some(shard) => shard::checkpoint(context.cache, &run_key, shard),
        None => plain_checkpoint(context.out, name),
    };
    let what = if symmetric {
        "comparing each pair of shapes once (the distance is symmetric)"
    } else {
        "comparing each ordered pair of shapes (probe, model)"
    };
    let stage = context
        .progress
        .stage(&format!("{name} compare"), what, pairs.list.len());
    let comparing = Instant::now();
    let run = pairwise(&pairs, &checkpoint, &run_key, known, &stage, |i, j| {
        no_panic(|| method.compare(&descriptions[i], &descriptions[j], (i, j), inputs))
            .with_context(|| format!("{name}: {} against {}", shapes[i].name, shapes[j].name))
    })?;
    // The cost of the records: the pairs computed here, and the shares of the entries the
    // known pairs came from (pairs resumed from a checkpoint have a cost no run recorded),
    // summed in the entries' order, so that two runs add the same numbers in the same order.
    let mut pair_cost = Cost::measured(run.computed, comparing.elapsed().as_secs_f64());
    let mut taken: BTreeMap<&str, usize> = BTreeMap::new();
    for entry_key in run.known.iter().filter_map(|pair| origin.get(pair)) {
        *taken.entry(entry_key.as_str()).or_default() += 1;
    }
    for (entry_key, count) in taken {
        pair_cost = pair_cost.plus(&Cost::read(context.cache, PAIR_COSTS, entry_key).share(count));
    }
    let entry_key = match shard {
        Some(shard) => {
            let key = shard::records_key(&run_key, shard);
            let records = shard::encode_records(n, symmetric, &run.records.of(&pairs.list));
            context.cache.put("shard-pairs", &key, &records)?;
            key
        }
        None => {
            context
                .cache
                .put("pairs", &run_key, &run.records.encode())?;
            pair_library::remember(context.cache, &pair_identity, &run_key, &hashes, symmetric)?;
            run_key.clone()
        }
    };
    pair_cost.write(context.cache, PAIR_COSTS, &entry_key)?;
    let _ = std::fs::remove_file(&checkpoint);
    let _ = std::fs::remove_dir(context.out.join("partial"));
    let from_shards = run.known.iter().filter(|p| of_shards.contains(p)).count();
    let counts = PairCounts {
        total: pairs.list.len(),
        computed: run.computed,
        resumed: run.resumed,
        from_other_sets: run.known.len() - from_shards,
        from_shards,
        from_cache: 0,
    };
    Ok(finish(run.records, counts, describe_seconds, pair_cost))
}

/// Where a run that is not a shard checkpoints a method's pairs: in its results folder.
fn plain_checkpoint(out: &Path, method: &str) -> PathBuf {
    out.join("partial").join(format!("{method}.pairs"))
}

/// `work()`, with a panic inside it (a bug in tisim or a library it uses, on rayon's workers
/// too) turned into an error, so that the run reports it against the shape or pair and the
/// other methods run on.
pub(crate) fn no_panic<T>(work: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".to_string());
        Err(anyhow!(
            "panicked: {message} (a bug in tisim: please report it with this input)"
        ))
    })
}

/// A method kind the runner can build from a config entry.
pub struct Registration {
    /// The config's `kind`.
    pub kind: &'static str,
    /// Builds the method from its entry's keys (everything but `kind` and `name`).
    pub parse: fn(name: &str, keys: &toml::Table, seed: u64) -> Result<Box<dyn Configured>>,
}

/// Every method kind. A new method is a module beside these and one line here.
pub fn registry() -> Vec<Registration> {
    vec![
        d2::REGISTRATION,
        gmds::REGISTRATION,
        icp::REGISTRATION,
        joint::REGISTRATION,
        shape_dna::REGISTRATION,
        #[cfg(test)]
        echo::REGISTRATION,
    ]
}

/// The config's methods, checked (keys, values, names, needs), and the order they run in.
pub struct Plan {
    /// The methods, in config order.
    pub methods: Vec<Box<dyn Configured>>,
    /// Indices into `methods`: each method after those it needs, otherwise in config order.
    pub order: Vec<usize>,
}

impl Plan {
    /// `config` with every default written out, the methods' included: the record of the
    /// experiment (a run's `config.toml`).
    pub fn resolved(&self, config: &Config) -> Config {
        let mut resolved = config.with_dataset_defaults();
        resolved.methods = self
            .methods
            .iter()
            .zip(&config.methods)
            .map(|(m, entry)| MethodConfig {
                kind: m.kind().to_string(),
                name: Some(m.name().to_string()),
                keys: m.resolved(),
                sweep: entry.sweep.clone(),
            })
            .collect();
        resolved
    }
}

/// Builds and checks every method of a config.
pub fn build(configs: &[MethodConfig], seed: u64) -> Result<Plan> {
    // Names become paths (matrices, plots, checkpoints): checked before anything is written.
    crate::config::check_method_names(configs)?;
    let registry = registry();
    let mut methods = Vec::with_capacity(configs.len());
    for (k, config) in configs.iter().enumerate() {
        let name = config.name();
        let registration = registry
            .iter()
            .find(|r| r.kind == config.kind)
            .ok_or_else(|| {
                let kinds: Vec<&str> = registry.iter().map(|r| r.kind).collect();
                anyhow!(
                    "methods[{k}]: unknown kind '{}' (tisim has {})",
                    config.kind,
                    kinds.join(", ")
                )
            })?;
        let method = (registration.parse)(&name, &config.keys, seed)
            .with_context(|| format!("methods[{k}] ('{name}')"))?;
        methods.push(method);
    }
    let mut names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        bail!(
            "methods: two methods are named '{}'; give one a `name`",
            w[0]
        );
    }
    let index: HashMap<&str, usize> = methods
        .iter()
        .enumerate()
        .map(|(k, m)| (m.name(), k))
        .collect();
    let mut needs: Vec<Vec<usize>> = Vec::with_capacity(methods.len());
    for (k, method) in methods.iter().enumerate() {
        let mut mine = Vec::new();
        for need in method.needs() {
            let Some(&other) = index.get(need.method.as_str()) else {
                bail!(
                    "methods[{k}] ('{}'): {} = \"{}\" names no method of this config (it has {})",
                    method.name(),
                    need.key,
                    need.method,
                    methods
                        .iter()
                        .map(|m| m.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            };
            if !need.kinds.contains(&methods[other].kind()) {
                bail!(
                    "methods[{k}] ('{}'): {} = \"{}\" is a {} method; it must be one of kind {}",
                    method.name(),
                    need.key,
                    need.method,
                    methods[other].kind(),
                    need.kinds.join(", ")
                );
            }
            method
                .check_need(&need, methods[other].kind(), &methods[other].resolved())
                .with_context(|| format!("methods[{k}] ('{}')", method.name()))?;
            mine.push(other);
        }
        needs.push(mine);
    }
    let order = dependency_order(&needs).map_err(|cycle| {
        let names: Vec<&str> = cycle.iter().map(|&k| methods[k].name()).collect();
        anyhow!(
            "methods: a cycle of needs ({}): each needs the next",
            names.join(" -> ")
        )
    })?;
    Ok(Plan { methods, order })
}

/// The order in which items run when item `k` needs the items `needs[k]`: at each step the
/// first item (by index) whose needs have run. A cycle is an error listing it.
fn dependency_order(needs: &[Vec<usize>]) -> std::result::Result<Vec<usize>, Vec<usize>> {
    let n = needs.len();
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        let Some(next) = (0..n).find(|&k| !done[k] && needs[k].iter().all(|&d| done[d])) else {
            // Every item left waits on another item left: follow the needs to a cycle.
            let mut path = vec![(0..n).find(|&k| !done[k]).expect("one is left")];
            loop {
                let last = *path.last().expect("not empty");
                let next = *needs[last]
                    .iter()
                    .find(|&&d| !done[d])
                    .expect("it waits on one");
                if let Some(start) = path.iter().position(|&k| k == next) {
                    let mut cycle = path[start..].to_vec();
                    cycle.push(next);
                    return Err(cycle);
                }
                path.push(next);
            }
        };
        done[next] = true;
        order.push(next);
    }
    Ok(order)
}

/// A method's keys as its `Keys` struct. Keys that were renamed are errors naming the new key
/// (so an old config fails loudly rather than silently changing meaning); serde names unknown
/// keys and bad values.
fn parse_keys<T: DeserializeOwned>(keys: &toml::Table, renamed: &[(&str, &str)]) -> Result<T> {
    for (old, new) in renamed {
        if keys.contains_key(*old) {
            bail!("`{old}` is no longer a key: {new}");
        }
    }
    toml::Value::Table(keys.clone())
        .try_into()
        .map_err(|e: toml::de::Error| anyhow!("{}", e.to_string().trim().replace('\n', " ")))
}

/// A method's entry read in its two parts: the sampling keys every method shares, and its own
/// `Keys` (see [`parse_keys`]). A key that is neither is named as serde names it, with the
/// sampling keys added to the keys it lists.
fn parse_entry<T: DeserializeOwned>(
    keys: &toml::Table,
    renamed: &[(&str, &str)],
) -> Result<(sampling::SamplingKeys, T)> {
    let (shared, own): (toml::Table, toml::Table) = keys
        .clone()
        .into_iter()
        .partition(|(key, _)| sampling::SamplingKeys::NAMES.contains(&key.as_str()));
    let sampling = parse_keys(&shared, &[])?;
    let own = parse_keys(&own, renamed).map_err(|e| {
        let text = e.to_string();
        if text.contains("unknown field") {
            anyhow!(
                "{text} (or one of the sampling keys `{}`)",
                sampling::SamplingKeys::NAMES.join("`, `")
            )
        } else {
            e
        }
    })?;
    Ok((sampling, own))
}

/// A `Keys` struct back as a table.
fn keys_table<T: Serialize>(keys: &T) -> toml::Table {
    toml::Table::try_from(keys).expect("method keys serialise to a table")
}

/// An entry's two parts back as one table (the resolved config).
fn entry_table<T: Serialize>(sampling: sampling::SamplingKeys, own: &T) -> toml::Table {
    let mut table = keys_table(&sampling);
    table.extend(keys_table(own));
    table
}

/// Runs every method of the plan in its order; each one's outcome, in config order, and the
/// records of those that finished.
pub fn run_all(plan: &Plan, context: &RunContext) -> (Vec<Result<Computed>>, Inputs) {
    let mut inputs = Inputs::default();
    let mut outcomes: Vec<Option<Result<Computed>>> = plan.methods.iter().map(|_| None).collect();
    // Each failed method's reason, for the methods that need it.
    let mut failed: HashMap<String, String> = HashMap::new();
    for &k in &plan.order {
        let method = &plan.methods[k];
        let missing: Vec<String> = method
            .needs()
            .into_iter()
            .filter(|need| !inputs.done.contains_key(&need.method))
            .map(|need| {
                let reason = failed.get(&need.method).map_or("", String::as_str);
                format!("{} ({reason})", need.method)
            })
            .collect();
        let outcome = if missing.is_empty() {
            method.compute(context, &inputs)
        } else {
            Err(anyhow!("it needs {}, which failed", missing.join(", ")))
        };
        match &outcome {
            Ok(computed) => inputs.add(method.as_ref(), computed),
            Err(e) => {
                failed.insert(method.name().to_string(), format!("{e:#}"));
            }
        }
        outcomes[k] = Some(outcome);
    }
    let outcomes = outcomes
        .into_iter()
        .map(|o| o.expect("every method runs once"))
        .collect();
    (outcomes, inputs)
}

#[cfg(test)]
mod tests {
    use super::{build, dependency_order};

    #[test]
    fn every_shipped_config_builds() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs");
        let mut checked = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let config = crate::config::Config::load(&path)
                    .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
                build(&config.methods, config.seed)
                    .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
                checked += 1;
            }
        }
        assert!(checked >= 5, "{checked} configs found in {}", dir.display());
    }

    /// `docs/configs.md`, the reference of every key, stays true: its annotated config loads
    /// and builds, every key that any part of it resolves to (every default written out) is
    /// written there (a commented `# key = ...` line counts), every method kind has an entry,
    /// and each method entry's values are that kind's defaults.
    #[test]
    fn the_config_reference_names_every_key_at_its_default() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let text = std::fs::read_to_string(root.join("docs/configs.md")).unwrap();
        let block = text
            .split("```toml\n")
            .nth(1)
            .and_then(|rest| rest.split("```").next())
            .expect("docs/configs.md has a ```toml block");
        let dir = std::env::temp_dir().join(format!("tisim-reference-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("reference.toml");
        std::fs::write(&path, block).unwrap();
        let config = crate::config::Config::load(&path).unwrap();
        let plan = build(&config.methods, config.seed).unwrap();
        let resolved = toml::Table::try_from(plan.resolved(&config)).unwrap();
        let written = |key: &str| {
            block.lines().any(|line| {
                let line = line.trim_start().trim_start_matches('#').trim_start();
                line.strip_prefix(key)
                    .is_some_and(|rest| rest.trim_start().starts_with('='))
            })
        };
        fn keys(table: &toml::Table, out: &mut Vec<String>) {
            for (key, value) in table {
                out.push(key.clone());
                match value {
                    toml::Value::Table(t) => keys(t, out),
                    toml::Value::Array(items) => {
                        for item in items {
                            if let toml::Value::Table(t) = item {
                                keys(t, out);
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
        let mut all = Vec::new();
        keys(&resolved, &mut all);
        // A table is written as its header, `[name]` or `[[name]]`.
        let header = |key: &str| {
            block.lines().any(|line| {
                let line = line.trim_start().trim_start_matches('#').trim_start();
                line.starts_with(&format!("[{key}]")) || line.starts_with(&format!("[[{key}]]"))
            })
        };
        let missing: Vec<&String> = all.iter().filter(|k| !written(k) && !header(k)).collect();
        assert!(
            missing.is_empty(),
            "docs/configs.md does not name {missing:?}"
        );
        for registration in super::registry() {
            if registration.kind == "echo" {
                continue;
            }
            let entry = config
                .methods
                .iter()
                .position(|m| m.kind == registration.kind)
                .unwrap_or_else(|| panic!("docs/configs.md has no {} entry", registration.kind));
            let bare = (registration.parse)("bare", &toml::Table::new(), config.seed)
                .or_else(|_| {
                    // A kind whose defaults need a key (Shape-DNA's sample mesh does not):
                    // the reference's own sampling keys.
                    let mut keys = toml::Table::new();
                    for key in ["sampling", "n_samples"] {
                        if let Some(v) = config.methods[entry].keys.get(key) {
                            keys.insert(key.into(), v.clone());
                        }
                    }
                    (registration.parse)("bare", &keys, config.seed)
                })
                .unwrap();
            assert_eq!(
                plan.methods[entry].resolved(),
                bare.resolved(),
                "docs/configs.md's {} entry is not that kind's defaults",
                registration.kind
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The absolute paths in `text`: words that start at a root (`/work/...`, with a second
    /// `/` after it, so a lone `/` or `1/2` is none) or at a drive (`C:\\...`, `C:/...`).
    fn absolute_paths(text: &str) -> Vec<&str> {
        text.split(|c: char| c.is_whitespace() || "\"',=()[]<>`".contains(c))
            .filter(|word| {
                let b = word.as_bytes();
                let rooted = b.first() == Some(&b'/')
                    && b.get(1)
                        .is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_')
                    && word[1..].contains('/');
                let drive = b.len() > 3
                    && b[0].is_ascii_alphabetic()
                    && b[1] == b':'
                    && matches!(b[2], b'/' | b'\\');
                rooted || drive
            })
            .collect()
    }

    #[test]
    fn absolute_paths_are_found() {
        let text =
            "source,/work/shared/data/cat0.off\n\"C:\\\\data\\\\x.off\" 1/2 a/b / http://x.org/y";
        assert_eq!(
            absolute_paths(text),
            ["/work/shared/data/cat0.off", "C:\\\\data\\\\x.off"]
        );
    }

    /// No text file of a committed results folder names a folder of the machine it was
    /// computed on: it is the same wherever it was computed, and travels as it is.
    fn assert_names_no_machine_path(folder: &std::path::Path) {
        let mut folders = vec![folder.to_path_buf()];
        while let Some(dir) = folders.pop() {
            for entry in std::fs::read_dir(&dir).unwrap() {
                let path = entry.unwrap().path();
                let text_file = path.extension().is_some_and(|e| {
                    ["csv", "json", "md", "toml", "txt"].contains(&&*e.to_string_lossy())
                });
                if path.is_dir() {
                    folders.push(path);
                } else if text_file {
                    let text = std::fs::read_to_string(&path).unwrap();
                    let found = absolute_paths(&text);
                    assert!(
                        found.is_empty(),
                        "{} names {} absolute path(s), such as {}: record paths relative to the data directory (scripts/relative_sources.py rewrites a folder)",
                        path.display(),
                        found.len(),
                        found[0]
                    );
                }
            }
        }
    }

    /// Every folder of committed results has its config in `configs/`, and a run's resolved
    /// config (its `config.toml`) is that config's today: rerunning the config reproduces it.
    #[test]
    fn every_committed_result_has_its_config() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut checked = 0;
        for entry in std::fs::read_dir(root.join("results")).unwrap() {
            let folder = entry.unwrap().path();
            let name = folder.file_name().unwrap().to_string_lossy().to_string();
            if !folder.is_dir() || name == "cache" {
                continue;
            }
            let config_path = root.join("configs").join(format!("{name}.toml"));
            let config = crate::config::Config::load(&config_path)
                .unwrap_or_else(|e| panic!("results/{name} has no sound config: {e:#}"));
            let resolved = folder.join("config.toml");
            if resolved.exists() {
                let committed: crate::config::Config =
                    toml::from_str(&std::fs::read_to_string(&resolved).unwrap())
                        .unwrap_or_else(|e| panic!("{}: {e}", resolved.display()));
                assert!(
                    committed
                        == build(&config.methods, config.seed)
                            .unwrap()
                            .resolved(&config),
                    "results/{name}/config.toml is not configs/{name}.toml resolved: rerun scripts/reproduce.sh"
                );
            }
            assert_names_no_machine_path(&folder);
            checked += 1;
        }
        // The folders scripts/reproduce.sh writes are all there.
        let script = std::fs::read_to_string(root.join("scripts/reproduce.sh")).unwrap();
        for line in script.lines().filter(|l| l.contains("configs/")) {
            let name = line
                .split("configs/")
                .nth(1)
                .and_then(|rest| rest.split(".toml").next())
                .unwrap();
            if !name.contains('$') {
                assert!(
                    root.join("results").join(name).is_dir(),
                    "scripts/reproduce.sh runs configs/{name}.toml but results/{name} is not committed"
                );
            }
        }
        assert!(checked >= 1, "no committed results found");
    }

    /// The libraries' enums are keys by their `serde` names (kebab-case of the variant) and
    /// named in reports and cache keys by their own `name()`: the two agree for every variant.
    #[test]
    fn library_enums_have_one_name_in_configs_and_reports() {
        fn same<T: serde::Serialize>(variants: &[T], name: impl Fn(&T) -> &'static str) {
            for v in variants {
                assert_eq!(
                    toml::Value::try_from(v).unwrap().as_str(),
                    Some(name(v)),
                    "{}",
                    name(v)
                );
            }
        }
        same(&geodesic::GeodesicMethod::ALL, |m| m.name());
        same(
            &[
                gmds::Weighting::Uniform,
                gmds::Weighting::Sammon,
                gmds::Weighting::Elastic,
            ],
            |w| w.name(),
        );
        same(
            &[
                gmds::Interpolation::ThreePoint,
                gmds::Interpolation::Bilinear,
            ],
            |i| i.name(),
        );
        same(
            &[
                gmds::Placement::Extremities,
                gmds::Placement::Sequential,
                gmds::Placement::Both,
            ],
            |p| p.name(),
        );
        same(
            &[
                ::joint::IntrinsicTerm::Global,
                ::joint::IntrinsicTerm::Local,
            ],
            |t| t.name(),
        );
        same(&[::joint::Misfit::Point, ::joint::Misfit::Plane], |m| {
            m.name()
        });
        same(
            &[::joint::Solver::ConjugateGradient, ::joint::Solver::Lbfgs],
            |s| s.name(),
        );
    }

    #[test]
    fn a_panic_in_a_method_becomes_its_error() {
        use rayon::prelude::*;
        let here: anyhow::Result<()> = super::no_panic(|| panic!("index 7 out of range"));
        let message = here.unwrap_err().to_string();
        assert!(
            message.contains("panicked: index 7 out of range"),
            "{message}"
        );
        // On rayon's workers too: the pool passes the panic on to the caller.
        let workers: anyhow::Result<()> = super::no_panic(|| {
            (0..64)
                .into_par_iter()
                .for_each(|i| assert!(i != 40, "at {i}"));
            Ok(())
        });
        assert!(workers.unwrap_err().to_string().contains("at 40"));
        assert_eq!(super::no_panic(|| Ok(3)).unwrap(), 3);
    }

    #[test]
    fn dependencies_run_first_and_cycles_are_named() {
        assert_eq!(
            dependency_order(&[vec![2], vec![], vec![1]]),
            Ok(vec![1, 2, 0])
        );
        assert_eq!(dependency_order(&[vec![], vec![]]), Ok(vec![0, 1]));
        assert_eq!(
            dependency_order(&[vec![], vec![2], vec![3], vec![1]]),
            Err(vec![1, 2, 3, 1])
        );
        assert_eq!(dependency_order(&[vec![0]]), Err(vec![0, 0]));
    }
}
