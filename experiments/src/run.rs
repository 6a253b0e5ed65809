//! `tisim run CONFIG`: the whole pipeline, from the config to the results folder.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use serde_json::json;

use crate::config::Config;
use crate::cost::Cost;
use crate::dataset::{self, Shape};
use crate::methods::{self, Computed, Configured, PairCounts, Plan, RunContext, Work};
use crate::outputs::{matrix_csv, npy_bytes, write_text};
use crate::plots;
use crate::progress::Progress;
use crate::shard::{self, Shard, ShardState};
use crate::store::{Cache, sha256_hex, write_atomic};

/// Options of a run beyond the config.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Folder under which `NAME/` and `cache/` go.
    pub results_root: PathBuf,
    /// The data directory from the command line or the environment, if any.
    pub data_dir: Option<PathBuf>,
    /// Hide progress bars.
    pub quiet: bool,
    /// The merge of a run split into this many shards: every pair must be in the cache
    /// (`tisim merge`).
    pub merge_of: Option<usize>,
}

/// One method's outcome.
struct MethodResult {
    name: String,
    matrix: eval::DistanceMatrix,
    roc: eval::RocCurve,
    roc_unwelded: Option<eval::RocCurve>,
    retrieval: eval::RetrievalScores,
    describe_seconds: f64,
    compare_seconds: f64,
    pairs: PairCounts,
    non_converged: usize,
    compare_key: String,
    /// What the describes and the pairs cost the runs that computed them.
    describe_cost: Cost,
    pair_cost: Cost,
    /// The shapes, and the pairs of the matrix (one a pair for a symmetric method, two for a
    /// directed one), of which the costs are a part.
    n_shapes: usize,
    n_pairs: usize,
    /// Core-seconds a shape described and a pair of the matrix, where known (from the costs,
    /// or from `summary.csv` for `tisim plot`).
    per_shape: Option<f64>,
    per_pair: Option<f64>,
}

impl MethodResult {
    /// A method's symmetric matrix scored (ROC with and without the welded shapes, retrieval),
    /// with nothing known yet of how it was computed.
    fn scored(name: String, matrix: eval::DistanceMatrix) -> Result<MethodResult> {
        let roc = eval::roc_curve(&matrix).with_context(|| format!("ROC of {name}"))?;
        let unwelded = matrix.subset(|i| !matrix.welded()[i]);
        let roc_unwelded = if unwelded.len() < matrix.len() {
            eval::roc_curve(&unwelded).ok()
        } else {
            None
        };
        Ok(MethodResult {
            retrieval: eval::retrieval_scores(&matrix),
            n_shapes: matrix.len(),
            n_pairs: matrix.len() * matrix.len().saturating_sub(1) / 2,
            name,
            matrix,
            roc,
            roc_unwelded,
            describe_seconds: 0.0,
            compare_seconds: 0.0,
            pairs: PairCounts::default(),
            non_converged: 0,
            compare_key: String::new(),
            describe_cost: Cost::default(),
            pair_cost: Cost::default(),
            per_shape: None,
            per_pair: None,
        })
    }

    /// Sets the costs a shape and a pair from `describe_cost` and `pair_cost`: a pair of the
    /// matrix costs a record's cost times its records (a joint method of several starts keeps
    /// one a start).
    fn with_costs(mut self) -> MethodResult {
        let records_a_pair = self.pairs.total as f64 / self.n_pairs.max(1) as f64;
        self.per_shape = self.describe_cost.per_item();
        self.per_pair = self.pair_cost.per_item().map(|c| c * records_a_pair);
        self
    }
}

/// A config ready for a command: its methods built (every key checked) before any work, its
/// data directory found, and the cache.
struct Loaded {
    config: Config,
    plan: Plan,
    data_dir: Option<PathBuf>,
    cache: Cache,
}

fn load(config_path: &Path, options: &RunOptions) -> Result<Loaded> {
    let config = Config::load(config_path)?;
    let plan = methods::build(&config.methods, config.seed)?;
    let data_dir = resolve_data_dir(&config, options)?;
    Ok(Loaded {
        config,
        plan,
        data_dir,
        cache: Cache::new(options.results_root.join("cache")),
    })
}

/// Runs an experiment; returns the results folder.
pub fn run(config_path: &Path, options: &RunOptions) -> Result<PathBuf> {
    let Loaded {
        config,
        plan,
        data_dir,
        cache,
    } = load(config_path, options)?;
    let out = options.results_root.join(&config.name);
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let progress = Progress::new(options.quiet);
    let mut stages: Vec<(String, f64)> = Vec::new();

    let started = Instant::now();
    let shapes = shapes(&config, data_dir.as_deref(), &cache, &progress)?;
    stages.push(("dataset".into(), started.elapsed().as_secs_f64()));

    // A method that fails (a shape it cannot describe, say) is reported and skipped: the other
    // methods' results are still written, and finished work stays in the cache. A method that
    // needs a failed one fails too.
    let context = RunContext {
        shapes: &shapes,
        cache: &cache,
        out: &out,
        progress: &progress,
        work: options.merge_of.map_or(Work::Whole, Work::Merge),
    };
    let (outcomes, _) = methods::run_all(&plan, &context);
    if let Some(count) = options.merge_of {
        refuse_unfinished_merge(count, &plan, &outcomes, &out, config_path, options)?;
    }
    let mut results = Vec::new();
    let mut failures: Vec<(String, String)> = Vec::new();
    for (method, outcome) in plan.methods.iter().zip(outcomes) {
        match outcome.and_then(|computed| {
            finish_method(
                method.as_ref(),
                computed,
                &shapes,
                &out,
                &config.output.matrices,
            )
        }) {
            Ok(result) => {
                stages.push((format!("{} describe", result.name), result.describe_seconds));
                stages.push((format!("{} compare", result.name), result.compare_seconds));
                results.push(result);
            }
            Err(e) => {
                let reason = format!("{e:#}");
                eprintln!("method {} failed: {reason}", method.name());
                failures.push((method.name().to_string(), reason));
            }
        }
    }

    write_text(
        &out.join("config.toml"),
        &toml::to_string_pretty(&plan.resolved(&config))?,
    )?;
    write_text(&out.join("shapes.csv"), &shapes_csv(&shapes))?;
    if shapes.iter().any(|s| s.welded) {
        write_text(&out.join("welds.csv"), &welds_csv(&shapes))?;
    }

    let sweeps = sweeps(&config, &results);
    let started = Instant::now();
    if config.output.plots {
        draw_figures(&config, &results, &sweeps, &out, &progress)?;
    }
    stages.push(("plots".into(), started.elapsed().as_secs_f64()));

    write_text(&out.join("summary.csv"), &summary_csv(&results))?;
    for sweep in &sweeps {
        write_text(
            &out.join(format!("sweep-{}.csv", sweep.name)),
            &sweep_csv(sweep),
        )?;
    }
    let mut summary = summary_md(&results, true);
    for (name, reason) in &failures {
        summary.push_str(&format!("\n**{name} failed:** {reason}\n"));
    }
    write_text(&out.join("summary.md"), &summary)?;
    write_text(
        &out.join("report.md"),
        &report_md(&config, &shapes, &results, &sweeps),
    )?;
    let mut manifest = manifest(&config, config_path, &shapes, &results, &stages);
    manifest["cache_damaged"] = json!(cache.damaged());
    manifest["failed_methods"] = json!(
        failures
            .iter()
            .map(|(name, reason)| json!({ "name": name, "error": reason }))
            .collect::<Vec<_>>()
    );
    write_atomic(
        &out.join("manifest.json"),
        serde_json::to_string_pretty(&manifest)?.as_bytes(),
    )?;
    if !failures.is_empty() {
        let names: Vec<&str> = failures.iter().map(|(n, _)| n.as_str()).collect();
        let others = if results.is_empty() {
            format!("its report is in {}", out.display())
        } else {
            format!("the others' results are in {}", out.display())
        };
        bail!(
            "{} of {} methods failed ({}); {others}",
            failures.len(),
            config.methods.len(),
            names.join(", "),
        );
    }
    Ok(out)
}

/// The figures of a results folder: the ROC curves, each method's MDS map and heat map, and
/// each sweep's plot, in the config's formats; how many files it wrote.
fn draw_figures(
    config: &Config,
    results: &[MethodResult],
    sweeps: &[Sweep],
    out: &Path,
    progress: &Progress,
) -> Result<usize> {
    if results.is_empty() {
        return Ok(0);
    }
    let mapped = config.output.mapped(results);
    let bar = progress.stage(
        "plots",
        "drawing ROC curves, MDS maps, heat maps and sweeps",
        mapped.len() + 1 + sweeps.len(),
    );
    let formats = &config.output.formats;
    let curves: Vec<(String, eval::RocCurve)> = results
        .iter()
        .map(|r| (r.name.clone(), r.roc.clone()))
        .collect();
    plots::roc_plot(&out.join("roc"), formats, &curves, false)?;
    if config.output.roc_log_far {
        plots::roc_plot(&out.join("roc-log"), formats, &curves, true)?;
    }
    bar.inc(1);
    for r in mapped {
        let embedding = eval::classical_mds(&r.matrix, 2)?;
        let stem = out.join(format!("mds-{}", r.name));
        plots::mds_map(&stem, formats, &r.name, &r.matrix, &embedding)?;
        let stem = out.join(format!("heatmap-{}", r.name));
        plots::heat_map(&stem, formats, &r.name, &r.matrix)?;
        bar.inc(1);
    }
    for sweep in sweeps {
        plots::sweep_plot(
            &out.join(format!("sweep-{}", sweep.name)),
            formats,
            &format!("{}: EER and cost against {}", sweep.name, sweep.key),
            &sweep.x_desc(),
            sweep.cost_desc(),
            !sweep.numeric,
            &sweep.points,
        )?;
        bar.inc(1);
    }
    bar.finish();
    let stems = 1 + usize::from(config.output.roc_log_far) + 2 * mapped.len() + sweeps.len();
    Ok(stems * formats.len())
}

/// `tisim plot FOLDER`: draws a results folder's figures again from its own files (its
/// resolved config, `shapes.csv`, `summary.csv` and the symmetric matrices in `distances/`),
/// with no cache, data or computation beyond the ROC curves and MDS maps: a folder that
/// travelled (or was made by an older tisim) gets today's figures. Returns the figures' count.
pub fn plot(folder: &Path, quiet: bool) -> Result<usize> {
    let config = Config::load(&folder.join("config.toml"))?;
    // The names a figure's file takes: a folder from elsewhere is checked as a config is.
    crate::config::check_method_names(&config.methods)
        .with_context(|| format!("{}", folder.join("config.toml").display()))?;
    let read = |file: &str| {
        let path = folder.join(file);
        std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))
    };
    let shapes = read("shapes.csv")?;
    let mut names = Vec::new();
    let (mut classes, mut welded) = (Vec::new(), Vec::new());
    for (k, line) in shapes.lines().enumerate().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let [_, name, class, is_welded, ..] = fields[..] else {
            bail!(
                "{}: line {}: too few columns",
                folder.join("shapes.csv").display(),
                k + 1
            );
        };
        names.push(name.to_string());
        classes.push(class.to_string());
        welded.push(is_welded == "true");
    }
    let summary = read("summary.csv")?;
    let mut lines = summary.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name);
    let (Some(describe), Some(compare)) = (column("describe_seconds"), column("compare_seconds"))
    else {
        bail!(
            "{}: not a tisim summary (no time columns)",
            folder.join("summary.csv").display()
        );
    };
    let mut results = Vec::new();
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        let name = fields[0].to_string();
        let at = folder.join("summary.csv");
        crate::config::check_plain_name(&format!("{}: method", at.display()), &name)?;
        let seconds = |k: usize| {
            fields
                .get(k)
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(0.0)
        };
        let values = read_matrix(&folder.join("distances"), &name, names.len())?;
        let matrix =
            eval::DistanceMatrix::new(names.clone(), classes.clone(), welded.clone(), values)
                .with_context(|| format!("{}: distances/{name}", folder.display()))?;
        let cost = |column_name: &str| {
            let k = column(column_name)?;
            fields.get(k)?.parse::<f64>().ok()
        };
        let mut result = MethodResult::scored(name, matrix)?;
        result.describe_seconds = seconds(describe);
        result.compare_seconds = seconds(compare);
        result.per_shape = cost("core_seconds_per_shape");
        result.per_pair = cost("core_seconds_per_pair");
        results.push(result);
    }
    let sweeps = sweeps(&config, &results);
    draw_figures(&config, &results, &sweeps, folder, &Progress::new(quiet))
}

/// A method's symmetric matrix from a results folder's `distances/`: the `.npy` file (exact)
/// where there is one, else the CSV (written to full precision).
fn read_matrix(distances: &Path, name: &str, n: usize) -> Result<ndarray::Array2<f64>> {
    let npy = distances.join(format!("{name}.npy"));
    if let Ok(bytes) = std::fs::read(&npy) {
        return crate::outputs::npy_matrix(&bytes, n)
            .with_context(|| format!("{}: not a {n} x {n} float64 matrix", npy.display()));
    }
    let csv = distances.join(format!("{name}.csv"));
    let text = std::fs::read_to_string(&csv)
        .with_context(|| format!("no distances of {name} in {}", distances.display()))?;
    let mut values = ndarray::Array2::zeros((n, n));
    let rows: Vec<&str> = text.lines().skip(1).collect();
    if rows.len() != n {
        bail!("{}: {} rows for {n} shapes", csv.display(), rows.len());
    }
    for (i, row) in rows.iter().enumerate() {
        let cells: Vec<&str> = row.split(',').skip(1).collect();
        if cells.len() != n {
            bail!(
                "{}: row {} has {} values for {n} shapes",
                csv.display(),
                i + 1,
                cells.len()
            );
        }
        for (j, cell) in cells.iter().enumerate() {
            values[[i, j]] = cell.parse().with_context(|| {
                format!("{}: row {}: {cell:?} is no number", csv.display(), i + 1)
            })?;
        }
    }
    Ok(values)
}

/// A merge writes the whole result or nothing: with shards of `count` unfinished, it names
/// them and how to rerun them, and the results folder keeps what it held (a finished earlier
/// run's files are not mixed with this one's).
fn refuse_unfinished_merge(
    count: usize,
    plan: &Plan,
    outcomes: &[Result<Computed>],
    out: &Path,
    config_path: &Path,
    options: &RunOptions,
) -> Result<()> {
    let mut unfinished: Vec<usize> = outcomes
        .iter()
        .filter_map(|outcome| outcome.as_ref().err()?.downcast_ref::<shard::Unfinished>())
        .flat_map(|u| u.shards.iter().copied())
        .collect();
    if unfinished.is_empty() {
        return Ok(());
    }
    unfinished.sort_unstable();
    unfinished.dedup();
    let mut failed = Vec::new();
    for (method, outcome) in plan.methods.iter().zip(outcomes) {
        if let Err(e) = outcome {
            eprintln!("method {} failed: {e:#}", method.name());
            failed.push(method.name());
        }
    }
    let script = out.join("slurm").join("pairs.sbatch");
    let slurm = if script.exists() {
        // Array task k with offset 0 is shard k + 1.
        let indices: Vec<String> = unfinished.iter().map(|k| (k - 1).to_string()).collect();
        format!(
            " or under Slurm with `sbatch --array={} --export=ALL,TISIM_SHARD_OFFSET=0 {}` (indices from the cluster's MaxArraySize up need the offset instead)",
            indices.join(","),
            script.display()
        )
    } else {
        String::new()
    };
    bail!(
        "the merge wrote nothing to {}: {} of {} methods failed ({}); shards {} of {count} have not finished: rerun each with `tisim run {} --results {} --shard K/{count}`{slurm}, then merge again",
        out.display(),
        failed.len(),
        plan.methods.len(),
        failed.join(", "),
        shard::list(&unfinished),
        config_path.display(),
        options.results_root.display()
    )
}

/// The data set of a run: at least two shapes.
fn shapes(
    config: &Config,
    data_dir: Option<&Path>,
    cache: &Cache,
    progress: &Progress,
) -> Result<Vec<Shape>> {
    let shapes = dataset::build(config, data_dir, cache, progress)?;
    if shapes.len() < 2 {
        bail!(
            "the data set has {} shape(s); at least two are needed",
            shapes.len()
        );
    }
    Ok(shapes)
}

/// What identifies a config's work for its shards' markers: the resolved config.
fn plan_key(plan: &Plan, config: &Config) -> Result<String> {
    Ok(sha256_hex(
        toml::to_string(&plan.resolved(config))?.as_bytes(),
    ))
}

/// `tisim run CONFIG --dataset-only`: the data set built (its meshes and welds left in the
/// cache) and nothing else. Returns what it did.
pub fn build_dataset(config_path: &Path, options: &RunOptions) -> Result<String> {
    let Loaded {
        config,
        data_dir,
        cache,
        ..
    } = load(config_path, options)?;
    let started = Instant::now();
    let shapes = shapes(
        &config,
        data_dir.as_deref(),
        &cache,
        &Progress::new(options.quiet),
    )?;
    Ok(format!(
        "data set of {}: {} shapes ({} welded) in {:.1} s, in the cache",
        config.name,
        shapes.len(),
        shapes.iter().filter(|s| s.welded).count(),
        started.elapsed().as_secs_f64()
    ))
}

/// `tisim run CONFIG --shard K/N`: the pairs shard K of N owns, of every method in dependency
/// order (with `describe_only`, the descriptions of the shapes it owns), left in the cache for
/// the merge. Returns what it did, one line a method.
pub fn run_shard(
    config_path: &Path,
    options: &RunOptions,
    shard: Shard,
    describe_only: bool,
) -> Result<String> {
    let Loaded {
        config,
        plan,
        data_dir,
        cache,
    } = load(config_path, options)?;
    let plan_key = plan_key(&plan, &config)?;
    shard::mark_started(&cache, &plan_key, shard)?;
    let outcome = (|| {
        let progress = Progress::new(options.quiet);
        let shapes = shapes(&config, data_dir.as_deref(), &cache, &progress)?;
        let context = RunContext {
            shapes: &shapes,
            cache: &cache,
            out: &options.results_root.join(&config.name),
            progress: &progress,
            work: if describe_only {
                Work::Describe(shard)
            } else {
                Work::Shard(shard)
            },
        };
        let (outcomes, _) = methods::run_all(&plan, &context);
        let mut lines = Vec::new();
        let mut failures = Vec::new();
        let mut owned = 0;
        for (method, outcome) in plan.methods.iter().zip(outcomes) {
            match outcome {
                Ok(computed) if describe_only => lines.push(format!(
                    "{}: described its shapes in {:.1} s",
                    method.name(),
                    computed.describe_seconds
                )),
                Ok(computed) => {
                    let p = computed.pairs;
                    owned += p.total;
                    lines.push(format!(
                        "{}: {} pairs of this shard ({} computed, {} from its checkpoint, {} already in the cache) in {:.1} s",
                        method.name(),
                        p.total,
                        p.computed,
                        p.resumed,
                        p.from_cache + p.from_other_sets + p.from_shards,
                        computed.describe_seconds + computed.compare_seconds
                    ));
                }
                Err(e) => failures.push(format!("method {} failed: {e:#}", method.name())),
            }
        }
        if !failures.is_empty() {
            bail!("{}", failures.join("; "));
        }
        if !describe_only && owned == 0 {
            lines.push(format!(
                "shard {shard} owns no pairs: {} shapes make fewer pairs than there are shards; nothing to do",
                shapes.len()
            ));
        }
        let stage = if describe_only {
            "describe stage"
        } else {
            "pairs"
        };
        Ok(format!(
            "shard {shard} of {} ({stage}):\n  {}",
            config.name,
            lines.join("\n  ")
        ))
    })();
    let error = outcome.as_ref().err().map(|e| format!("{e:#}"));
    shard::mark_finished(&cache, &plan_key, shard, error.as_deref())?;
    outcome.with_context(|| format!("shard {shard}"))
}

/// `tisim status CONFIG`: per method, how many pairs the cache and the checkpoints hold, and
/// what became of each shard of every split of the config that ran here (no Slurm accounting).
pub fn status(config_path: &Path, options: &RunOptions) -> Result<String> {
    let Loaded {
        config,
        plan,
        data_dir,
        cache,
    } = load(config_path, options)?;
    let progress = Progress::new(true);
    let shapes = shapes(&config, data_dir.as_deref(), &cache, &progress)?;
    let context = RunContext {
        shapes: &shapes,
        cache: &cache,
        out: &options.results_root.join(&config.name),
        progress: &progress,
        work: Work::Status,
    };
    let (outcomes, _) = methods::run_all(&plan, &context);
    let mut text = format!("{}: {} shapes\n", config.name, shapes.len());
    for (method, outcome) in plan.methods.iter().zip(outcomes) {
        let line = match outcome {
            Ok(computed) => {
                let p = computed.pairs;
                if p.from_cache == p.total {
                    format!("{} of {} pairs: done", p.total, p.total)
                } else {
                    format!(
                        "{} of {} pairs in the cache, {} in finished shards' records, {} in the checkpoints of runs or shards that are running or were killed, {} from runs of other shape sets",
                        p.from_cache, p.total, p.from_shards, p.resumed, p.from_other_sets
                    )
                }
            }
            Err(e) => format!("unknown ({e:#})"),
        };
        text.push_str(&format!("  {}: {line}\n", method.name()));
    }
    let splits = shard::states(&cache, &plan_key(&plan, &config)?);
    if splits.is_empty() {
        text.push_str("no shards of this config have run here\n");
    }
    for (count, states) in splits {
        let named = |wanted: fn(&ShardState) -> bool| -> Vec<String> {
            states
                .iter()
                .enumerate()
                .filter(|(_, s)| wanted(s))
                .map(|(k, _)| (k + 1).to_string())
                .collect()
        };
        let list = |v: Vec<String>| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(", ")
            }
        };
        text.push_str(&format!(
            "split into {count} shards: finished {}; failed {}; started, not finished (running or killed) {}; not started {}\n",
            list(named(|s| *s == ShardState::Done)),
            list(named(|s| matches!(s, ShardState::Failed(_)))),
            list(named(|s| *s == ShardState::Started)),
            list(named(|s| *s == ShardState::NotStarted)),
        ));
        for (k, state) in states.iter().enumerate() {
            if let ShardState::Failed(error) = state {
                text.push_str(&format!("  shard {}/{count} failed: {error}\n", k + 1));
            }
        }
    }
    Ok(text)
}

pub(crate) fn resolve_data_dir(config: &Config, options: &RunOptions) -> Result<Option<PathBuf>> {
    if !config.needs_data_dir() {
        return Ok(None);
    }
    let dir = config.data_dir.clone().or_else(|| options.data_dir.clone());
    let Some(dir) = dir else {
        bail!(
            "this config reads mesh files but no data directory is set: set TISIM_DATA_DIR (or pass --data-dir, or data_dir in the config) to the folder that holds tosca/ and sumner/"
        );
    };
    if !dir.is_dir() {
        bail!(
            "data directory {} does not exist: set TISIM_DATA_DIR (or --data-dir) to the folder that holds tosca/ and sumner/",
            dir.display()
        );
    }
    Ok(Some(dir))
}

/// Writes a method's matrices (in `formats`: `csv`, `npy`) and scores it.
fn finish_method(
    method: &dyn Configured,
    computed: Computed,
    shapes: &[Shape],
    out: &Path,
    formats: &[String],
) -> Result<MethodResult> {
    let name = method.name().to_string();
    let names: Vec<String> = shapes.iter().map(|s| s.name.clone()).collect();
    let matrix = eval::DistanceMatrix::new(
        names.clone(),
        shapes.iter().map(|s| s.class.clone()).collect(),
        shapes.iter().map(|s| s.welded).collect(),
        computed.directed,
    )
    .with_context(|| format!("{name}: distance matrix"))?;
    let symmetric = matrix.symmetrized(method.symmetrization());
    let distances = out.join("distances");
    let mut matrices = vec![(name.clone(), &symmetric)];
    let directed = format!("{name}.directed");
    if !method.is_symmetric() {
        matrices.push((directed, &matrix));
    }
    let wants = |format: &str| formats.iter().any(|f| f == format);
    for (file, m) in matrices {
        if wants("csv") {
            write_text(
                &distances.join(format!("{file}.csv")),
                &matrix_csv(&names, m.values()),
            )?;
        }
        if wants("npy") {
            write_atomic(
                &distances.join(format!("{file}.npy")),
                &npy_bytes(m.values()),
            )?;
        }
    }

    Ok(MethodResult {
        describe_seconds: computed.describe_seconds,
        compare_seconds: computed.compare_seconds,
        pairs: computed.pairs,
        non_converged: computed.non_converged,
        compare_key: method.compare_key(),
        n_pairs: shapes.len() * (shapes.len() - 1) / if method.is_symmetric() { 2 } else { 1 },
        describe_cost: computed.describe_cost,
        pair_cost: computed.pair_cost,
        ..MethodResult::scored(name, symmetric)?
    }
    .with_costs())
}

fn shapes_csv(shapes: &[Shape]) -> String {
    // `source` is a file's path relative to the data directory, and `input_sha256` the SHA-256
    // of its bytes (of the mesh, for a generated or welded shape): which file it was, on any
    // machine.
    let mut text = String::from(
        "index,name,class,welded,n_vertices,n_triangles,n_components,source,input_sha256\n",
    );
    for (i, s) in shapes.iter().enumerate() {
        text.push_str(&format!(
            "{i},{},{},{},{},{},{},{},{}\n",
            s.name,
            s.class,
            s.welded,
            s.mesh.n_vertices(),
            s.mesh.n_triangles(),
            s.n_components,
            s.source,
            s.input_hash
        ));
    }
    text
}

/// One row per welded shape: its welds and how much they shortened its geodesics.
fn welds_csv(shapes: &[Shape]) -> String {
    let mut text = String::from(
        "name,class,welds,requested,max_gap,mean_shortening,share_shortened,max_shortening,newly_connected_pairs\n",
    );
    for s in shapes.iter().filter(|s| s.welded) {
        let (Some(w), Some(g)) = (&s.welds, &s.shortening) else {
            continue;
        };
        let max_gap = w.gaps.iter().copied().fold(0.0, f64::max);
        text.push_str(&format!(
            "{},{},{},{},{max_gap:.6},{:.6},{:.6},{:.6},{}\n",
            s.name,
            s.class,
            w.pairs.len(),
            w.requested,
            g.mean,
            g.share_shortened,
            g.max,
            g.newly_connected
        ));
    }
    text
}

/// The report's section on welded shapes, or nothing when there are none.
fn welds_md(shapes: &[Shape]) -> String {
    let welded: Vec<&Shape> = shapes.iter().filter(|s| s.welded).collect();
    let Some(n_sources) = welded
        .iter()
        .find_map(|s| s.shortening.map(|g| g.n_sources))
    else {
        return String::new();
    };
    let mut text = format!(
        "## Welded shapes\n\nHow much each variant's welds shortened its geodesics: from {n_sources} farthest-point sources to every vertex, the relative shortening 1 - d_welded / d_original (mean, share of pairs shortened by more than {}%, largest). Per-class means at the end.\n\n| shape | welds | weld geodesic before → after | mean % | shortened pairs % | max % |\n|---|---:|---|---:|---:|---:|\n",
        100.0 * datasets::SHORTENED_BY
    );
    let mut by_class: std::collections::BTreeMap<&str, Vec<f64>> = Default::default();
    for s in &welded {
        let (Some(w), Some(g)) = (&s.welds, &s.shortening) else {
            continue;
        };
        let geodesics: Vec<String> = w
            .geodesic_before
            .iter()
            .zip(&w.geodesic_after)
            .map(|(b, a)| format!("{b:.3} → {a:.3}"))
            .collect();
        text.push_str(&format!(
            "| {} | {} | {} | {:.2} | {:.1} | {:.1} |\n",
            s.name,
            w.pairs.len(),
            geodesics.join(", "),
            100.0 * g.mean,
            100.0 * g.share_shortened,
            100.0 * g.max
        ));
        by_class.entry(&s.class).or_default().push(g.mean);
    }
    text.push_str("\n| class | welded shapes | mean shortening % |\n|---|---:|---:|\n");
    for (class, means) in by_class {
        text.push_str(&format!(
            "| {class} | {} | {:.2} |\n",
            means.len(),
            100.0 * means.iter().sum::<f64>() / means.len() as f64
        ));
    }
    text.push('\n');
    text
}

fn percent(x: f64) -> String {
    format!("{:.2}", 100.0 * x)
}

fn summary_csv(results: &[MethodResult]) -> String {
    let mut text = String::from(
        "method,eer_percent,eer_unwelded_percent,auc,nearest_neighbor,first_tier,second_tier,dcg,describe_seconds,compare_seconds,core_seconds_per_shape,core_seconds_per_pair\n",
    );
    // Costs to full precision: `tisim plot` draws the sweeps' cost panels from them.
    let known = |x: Option<f64>| x.map(|x| format!("{x}")).unwrap_or_default();
    for r in results {
        text.push_str(&format!(
            "{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.2},{:.2},{},{}\n",
            r.name,
            percent(r.roc.eer),
            r.roc_unwelded
                .as_ref()
                .map(|c| percent(c.eer))
                .unwrap_or_default(),
            r.roc.auc,
            r.retrieval.nearest_neighbor,
            r.retrieval.first_tier,
            r.retrieval.second_tier,
            r.retrieval.dcg,
            r.describe_seconds,
            r.compare_seconds,
            known(r.per_shape),
            known(r.per_pair),
        ));
    }
    text
}

/// The summary table; with `timings`, a time column (which differs between reruns).
fn summary_md(results: &[MethodResult], timings: bool) -> String {
    let mut text =
        String::from("| method | EER % | EER % without welded | AUC | NN | FT | ST | DCG |");
    text.push_str(if timings {
        " time of this run (s) | cost a shape (core-s) | cost a pair (core-s) |\n"
    } else {
        "\n"
    });
    text.push_str("|---|---:|---:|---:|---:|---:|---:|---:|");
    text.push_str(if timings { "---:|---:|---:|\n" } else { "\n" });
    for r in results {
        let unwelded = r
            .roc_unwelded
            .as_ref()
            .map(|c| percent(c.eer))
            .unwrap_or_else(|| "–".into());
        let retrieval = &r.retrieval;
        text.push_str(&format!(
            "| {} | {} | {unwelded} | {:.4} | {:.3} | {:.3} | {:.3} | {:.3} |",
            r.name,
            percent(r.roc.eer),
            r.roc.auc,
            retrieval.nearest_neighbor,
            retrieval.first_tier,
            retrieval.second_tier,
            retrieval.dcg,
        ));
        if timings {
            // A method whose pairs all came from the cache (or another method's records)
            // took only the time to read them, which is no measure of the method.
            let seconds = r.describe_seconds + r.compare_seconds;
            if r.pairs.computed + r.pairs.resumed == 0 {
                text.push_str(&format!(" {seconds:.1}, every pair from the cache |"));
            } else {
                text.push_str(&format!(" {seconds:.1} |"));
            }
            let cost = |x: Option<f64>| x.map_or("–".to_string(), significant);
            text.push_str(&format!(" {} | {} |", cost(r.per_shape), cost(r.per_pair)));
        }
        text.push('\n');
    }
    if timings {
        text.push_str(&costs_note(results));
    }
    text
}

/// `x` to three significant digits (costs span microseconds to hours).
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// What the summary's costs are, where they were measured and what of them is unknown.
fn costs_note(results: &[MethodResult]) -> String {
    let mut machines: Vec<String> = Vec::new();
    let mut partial: Vec<String> = Vec::new();
    for r in results {
        for run in r.describe_cost.runs.iter().chain(&r.pair_cost.runs) {
            let modified = match run.modified {
                Some(false) => "",
                Some(true) => " with uncommitted changes",
                None => " (changes unknown)",
            };
            let machine = format!(
                "{} worker threads of a {}-core machine, at revision {}{modified}",
                run.threads,
                run.cores,
                &run.revision[..run.revision.len().min(12)]
            );
            if !machines.contains(&machine) {
                machines.push(machine);
            }
        }
        let (shapes, pairs) = (r.describe_cost.items(), r.pair_cost.items());
        if shapes.round() < r.n_shapes as f64 || pairs.round() < r.pairs.total as f64 {
            partial.push(format!(
                "{} (describes of {} of {} shapes, {} of {} pair records)",
                r.name,
                shapes.round(),
                r.n_shapes,
                pairs.round(),
                r.pairs.total
            ));
        }
    }
    let mut text = String::from(
        "\nCosts are those of the runs that computed the records, kept with them in the cache, so a rerun from the cache or a merge of shards gives them too: core-seconds (wall seconds times worker threads) to describe a shape and to compare a pair (a joint method's starts together).",
    );
    if !machines.is_empty() {
        text.push_str(&format!(" Measured on {}.", machines.join("; ")));
    }
    if !partial.is_empty() {
        text.push_str(&format!(
            " Known in part (the rest were resumed from a checkpoint, or computed before records kept their cost): {}.",
            partial.join(", ")
        ));
    }
    text.push('\n');
    text
}

/// The methods of one `sweep` entry, in config order, with their figures.
struct Sweep {
    /// The entry's name (the methods are `NAME-VALUE`).
    name: String,
    /// The swept key.
    key: String,
    /// Whether every value is a number (then x is the value, or its log10 on `log_axis`).
    numeric: bool,
    /// Whether x is log10 of the values (all positive and spanning a factor of 10 or more).
    log_axis: bool,
    /// One per method that finished, in config order.
    points: Vec<plots::SweepPoint>,
    /// The methods' names, beside `points`.
    methods: Vec<String>,
    /// Each method's time in this run and its cost a pair where known, beside `points`.
    seconds: Vec<(f64, Option<f64>)>,
    /// Whether the points' `cost` is the cost a pair (every member's is known), else the
    /// time of this run.
    by_cost: bool,
}

impl Sweep {
    fn cost_desc(&self) -> &'static str {
        if self.by_cost {
            "cost a pair (core-s)"
        } else {
            "time of this run (s)"
        }
    }

    fn x_desc(&self) -> String {
        if self.log_axis {
            format!("log10 {}", self.key)
        } else {
            self.key.clone()
        }
    }
}

/// The config's sweeps, from the methods that finished.
fn sweeps(config: &Config, results: &[MethodResult]) -> Vec<Sweep> {
    // (sweep name, swept key, its methods with their values), in config order.
    type Group = (String, String, Vec<(String, toml::Value)>);
    let mut groups: Vec<Group> = Vec::new();
    for entry in &config.methods {
        let (Some(member), Some(value)) = (&entry.sweep, entry.swept_value()) else {
            continue;
        };
        let member_of = (entry.name(), value.clone());
        match groups.iter_mut().find(|g| g.0 == member.of) {
            Some(group) => group.2.push(member_of),
            None => groups.push((member.of.clone(), member.key.clone(), vec![member_of])),
        }
    }
    groups
        .into_iter()
        .map(|(name, key, members)| {
            let numbers: Vec<Option<f64>> = members
                .iter()
                .map(|(_, v)| match v {
                    toml::Value::Integer(i) => Some(*i as f64),
                    toml::Value::Float(x) => Some(*x),
                    _ => None,
                })
                .collect();
            let numeric = numbers.iter().all(Option::is_some);
            let values: Vec<f64> = numbers.iter().flatten().copied().collect();
            let (lo, hi) = values
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
            let log_axis = numeric && lo > 0.0 && hi >= 10.0 * lo;
            let mut points = Vec::new();
            let mut methods = Vec::new();
            let mut seconds = Vec::new();
            for (k, ((method, value), number)) in members.iter().zip(&numbers).enumerate() {
                let Some(r) = results.iter().find(|r| &r.name == method) else {
                    continue;
                };
                let x = match number {
                    Some(v) if log_axis => v.log10(),
                    Some(v) => *v,
                    None => k as f64,
                };
                points.push(plots::SweepPoint {
                    label: crate::config::value_label(value).unwrap_or_default(),
                    x,
                    eer: 100.0 * r.roc.eer,
                    eer_unwelded: r.roc_unwelded.as_ref().map(|c| 100.0 * c.eer),
                    cost: r.per_pair.unwrap_or(r.describe_seconds + r.compare_seconds),
                });
                methods.push(method.clone());
                seconds.push((r.describe_seconds + r.compare_seconds, r.per_pair));
            }
            // What each member costs a pair, where every member's records say; else (records
            // from before they kept costs) the time of this run.
            let by_cost = seconds.iter().all(|(_, c)| c.is_some());
            if !by_cost {
                for (point, (time, _)) in points.iter_mut().zip(&seconds) {
                    point.cost = *time;
                }
            }
            Sweep {
                name,
                key,
                numeric,
                log_axis,
                points,
                methods,
                seconds,
                by_cost,
            }
        })
        .filter(|s| !s.points.is_empty())
        .collect()
}

fn sweep_csv(sweep: &Sweep) -> String {
    let mut text = format!(
        "{},method,eer_percent,eer_unwelded_percent,seconds,core_seconds_per_pair\n",
        sweep.key
    );
    for ((p, method), (time, per_pair)) in
        sweep.points.iter().zip(&sweep.methods).zip(&sweep.seconds)
    {
        text.push_str(&format!(
            "{},{method},{:.2},{},{time:.2},{}\n",
            p.label,
            p.eer,
            p.eer_unwelded
                .map(|e| format!("{e:.2}"))
                .unwrap_or_default(),
            per_pair.map(|c| format!("{c:.6}")).unwrap_or_default()
        ));
    }
    text
}

/// The report's table of one sweep (no times: they differ between reruns).
fn sweep_md(sweep: &Sweep) -> String {
    let mut text = format!(
        "| {} | method | EER % | EER % without welded |\n|---|---|---:|---:|\n",
        sweep.key
    );
    for (p, method) in sweep.points.iter().zip(&sweep.methods) {
        text.push_str(&format!(
            "| {} | {method} | {:.2} | {} |\n",
            p.label,
            p.eer,
            p.eer_unwelded
                .map(|e| format!("{e:.2}"))
                .unwrap_or_else(|| "–".into())
        ));
    }
    text
}

/// A line on the shapes' components: the shapes of several are named with their counts.
fn components_md(shapes: &[Shape]) -> String {
    let several: Vec<String> = shapes
        .iter()
        .filter(|s| s.n_components > 1)
        .map(|s| format!("{} ({})", s.name, s.n_components))
        .collect();
    if several.is_empty() {
        "Every shape is one connected surface.\n\n".to_string()
    } else {
        format!(
            "Shapes of several components (`shapes.csv` has every count; intrinsic methods refuse them, extrinsic ones sample every component by its area): {}.\n\n",
            several.join(", ")
        )
    }
}

fn report_md(
    config: &Config,
    shapes: &[Shape],
    results: &[MethodResult],
    sweeps: &[Sweep],
) -> String {
    let mut classes: Vec<&str> = shapes.iter().map(|s| s.class.as_str()).collect();
    classes.sort_unstable();
    classes.dedup();
    let n_welded = shapes.iter().filter(|s| s.welded).count();
    let mut text = format!("# {}\n\n{}\n\n", config.name, config.description);
    text.push_str(&format!(
        "{} shapes in {} classes ({}), {} of them welded variants. Scale normalisation: {}.\n\n",
        shapes.len(),
        classes.len(),
        classes.join(", "),
        n_welded,
        serde_json::to_value(config.preprocess.scale)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default()
    ));
    text.push_str(&components_md(shapes));
    text.push_str("## Summary\n\n");
    text.push_str(&summary_md(results, false));
    text.push_str("\nEER: equal error rate of the ROC over all pairs i < j (see the `eval` crate's `roc` module). NN, FT, ST, DCG: retrieval scores of the Princeton Shape Benchmark.\n\n");
    text.push_str(&welds_md(shapes));
    for sweep in sweeps {
        text.push_str(&format!(
            "## Sweep {}: {}\n\n{}\n",
            sweep.name,
            sweep.key,
            sweep_md(sweep)
        ));
        if config.output.plots {
            let ext = if config.output.formats.iter().any(|f| f == "png") {
                "png"
            } else {
                "svg"
            };
            text.push_str(&format!(
                "![Sweep {}](sweep-{}.{ext})\n\n",
                sweep.name, sweep.name
            ));
        }
    }
    if config.output.plots {
        let ext = if config.output.formats.iter().any(|f| f == "png") {
            "png"
        } else {
            "svg"
        };
        text.push_str(&format!("## ROC curves\n\n![ROC](roc.{ext})\n\n"));
        if config.output.roc_log_far {
            text.push_str(&format!("![ROC, log FAR](roc-log.{ext})\n\n"));
        }
        for r in config.output.mapped(results) {
            text.push_str(&format!(
                "## {}\n\n![MDS map](mds-{}.{ext})\n\n![Distances](heatmap-{}.{ext})\n\n",
                r.name, r.name, r.name
            ));
        }
    }
    text.push_str("Files: `distances/METHOD.csv` and `.npy` (symmetric matrices, rows and columns in the order of `shapes.csv`; for asymmetric methods also `METHOD.directed.*`, row i the distance from shape i to each shape), `summary.csv`, `welds.csv` (welded variants: welds and geodesic shortening), `manifest.json` (inputs, parameters, timings), `config.toml` (the resolved config).\n");
    text
}

/// A path as a manifest records it: relative to the current folder where it is inside it (as
/// `configs/default.toml` is, run from the repository), else its file name: a folder's files
/// name no machine's folders.
fn portable_path(path: &Path) -> String {
    let relative = std::env::current_dir().ok().and_then(|cwd| {
        std::path::absolute(path)
            .ok()?
            .strip_prefix(cwd)
            .ok()
            .map(Path::to_path_buf)
    });
    let shown = match relative {
        Some(relative) => relative,
        None if path.is_relative() => path.to_path_buf(),
        None => path.file_name().map(PathBuf::from).unwrap_or_default(),
    };
    shown.to_string_lossy().replace('\\', "/")
}

fn manifest(
    config: &Config,
    config_path: &Path,
    shapes: &[Shape],
    results: &[MethodResult],
    stages: &[(String, f64)],
) -> serde_json::Value {
    json!({
        "tisim_version": crate::revision::VERSION,
        // The code that made the folder: the build's revision, not the current folder's.
        "git_revision": crate::revision::GIT_REVISION,
        "git_modified": crate::revision::git_modified(),
        "config_file": portable_path(config_path),
        "config": config,
        "shapes": shapes.iter().map(|s| json!({
            "name": s.name,
            "class": s.class,
            "welded": s.welded,
            "source": s.source,
            "input_sha256": s.input_hash,
            "mesh_sha256": s.hash,
            "n_vertices": s.mesh.n_vertices(),
            "n_triangles": s.mesh.n_triangles(),
            "repairs": s.repairs,
            "scale_factor": s.scale_factor,
            "welds": s.welds,
            "geodesic_shortening": s.shortening.map(|g| json!({
                "n_sources": g.n_sources,
                "n_pairs": g.n_pairs,
                "mean": g.mean,
                "share_shortened": g.share_shortened,
                "shortened_by": datasets::SHORTENED_BY,
                "max": g.max,
                "newly_connected": g.newly_connected,
            })),
        })).collect::<Vec<_>>(),
        "methods": results.iter().map(|r| json!({
            "name": r.name,
            "parameters": r.compare_key,
            "non_converged": r.non_converged,
            "pairs": r.pairs,
            // What the records cost the runs that computed them (this run's own time is in
            // stages_seconds): describes by shape, pairs by record (a joint method's per
            // start), and core-seconds a pair of the matrix.
            "cost": {
                "describe": r.describe_cost.report(r.n_shapes),
                "pairs": r.pair_cost.report(r.pairs.total),
                "core_seconds_per_shape": r.per_shape,
                "core_seconds_per_pair": r.per_pair,
            },
            "eer": r.roc.eer,
            "auc": r.roc.auc,
        })).collect::<Vec<_>>(),
        "stages_seconds": stages.iter().map(|(name, s)| json!({"stage": name, "seconds": s})).collect::<Vec<_>>(),
    })
}
