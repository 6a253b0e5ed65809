//! The command line: clap's commands, each a call into the runner's modules.

use crate::{pareto, run, shard, slurm, store};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "tisim",
    version = crate::revision::LONG_VERSION,
    about = "Topology-invariant similarity of nonrigid shapes (Bronstein, Bronstein and Kimmel 2009)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run an experiment config: results go to RESULTS/NAME/.
    Run {
        /// The TOML config (see configs/).
        config: PathBuf,
        #[command(flatten)]
        folders: Folders,
        /// Worker threads (default: $SLURM_CPUS_PER_TASK under Slurm, else all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Compute only shard K of N (1 to N) of every method's pairs, leaving its records in
        /// the cache for `tisim merge` (or a plain run); writes no results.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// With --shard: only describe the shapes this shard owns (a first stage, so that
        /// each shape is described once).
        #[arg(long, requires = "shard")]
        describe_only: bool,
        /// Only build the data set (read, repair and weld the shapes), leaving it in the cache:
        /// the first stage of a sharded run, so that no shard welds a shape again.
        #[arg(long, conflicts_with = "shard")]
        dataset_only: bool,
        /// No progress bars.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Write the results of a run split into N shards from their records; fails, naming the
    /// shards, if any pair is missing (where a plain `run` would compute it).
    Merge {
        /// The TOML config the shards ran.
        config: PathBuf,
        /// How many shards the run was split into.
        #[arg(long)]
        tasks: usize,
        #[command(flatten)]
        folders: Folders,
        /// Worker threads (default: $SLURM_CPUS_PER_TASK under Slurm, else all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bars.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Write (and with --submit, submit) Slurm batch scripts that run CONFIG as N shards: a
    /// describe array, a pairs array after it and a merge job after that, in
    /// RESULTS/NAME/slurm/.
    Slurm {
        /// The TOML config.
        config: PathBuf,
        /// Shards: tasks of each array stage.
        #[arg(long)]
        tasks: usize,
        #[command(flatten)]
        folders: Folders,
        /// Partition (default: the cluster's).
        #[arg(long)]
        partition: Option<String>,
        /// Time limit of each task.
        #[arg(long, default_value = "12:00:00")]
        time: String,
        /// CPUs of each task (its worker threads).
        #[arg(long, default_value_t = 2)]
        cpus_per_task: usize,
        /// Memory of each task.
        #[arg(long, default_value = "4G")]
        mem: String,
        /// The cluster's MaxArraySize (default: read from `scontrol show config`).
        #[arg(long)]
        max_array_size: Option<usize>,
        /// Submit the jobs with sbatch, printing their ids.
        #[arg(long)]
        submit: bool,
    },
    /// How far a config's run is, from the cache and checkpoints alone: pairs done per method,
    /// and which shards finished, failed or have not started.
    Status {
        /// The TOML config.
        config: PathBuf,
        #[command(flatten)]
        folders: Folders,
    },
    /// Pareto frontiers of named pairs by a joint method of the config, with the deformed probe
    /// at every λ: RESULTS/NAME/pareto/ (frontier.csv, frontier.png, morph pictures, OFF meshes).
    Pareto {
        /// The TOML config (see configs/).
        config: PathBuf,
        /// Pairs of shape names, probe first: PROBE:MODEL,PROBE:MODEL.
        #[arg(long, value_delimiter = ',', required = true)]
        pairs: Vec<String>,
        /// The joint method (default: the config's first of kind "joint").
        #[arg(long)]
        method: Option<String>,
        /// Write to RESULTS/NAME/pareto-LABEL/ instead of RESULTS/NAME/pareto/ (several sets of
        /// pairs from one config).
        #[arg(long)]
        label: Option<String>,
        /// Only the frontiers (frontier.csv, frontier.png, pareto.md): no morph pictures or meshes.
        #[arg(long)]
        no_morphs: bool,
        #[command(flatten)]
        folders: Folders,
        /// No progress bars.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Draw a results folder's figures again from its own files (config.toml, shapes.csv,
    /// summary.csv, distances/): ROC curves, MDS maps, heat maps and sweeps, in the config's
    /// formats. Needs no cache and no shape data.
    Plot {
        /// A results folder (RESULTS/NAME).
        folder: PathBuf,
        /// No progress bars.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Show what the mesh layer reads from each file: counts, repairs, components, area.
    Inspect {
        /// Mesh files (OFF, OBJ, PLY).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Write a welded variant of a mesh and a JSON report of its welds.
    Weld {
        /// Input mesh.
        input: PathBuf,
        /// Output mesh (.off or .obj).
        output: PathBuf,
        /// Welds to search for.
        #[arg(long, default_value_t = datasets::WeldParams::default().n_welds)]
        n_welds: usize,
        /// Largest gap, relative to sqrt(area).
        #[arg(long, default_value_t = datasets::WeldParams::default().max_gap)]
        max_gap: f64,
        /// Smallest geodesic distance before welding, relative to sqrt(area).
        #[arg(long, default_value_t = datasets::WeldParams::default().min_geodesic)]
        min_geodesic: f64,
        /// Smallest distance between welds, relative to sqrt(area).
        #[arg(long, default_value_t = datasets::WeldParams::default().min_separation)]
        min_separation: f64,
        /// Geodesic solver of the search and the report: fast-marching, kimmel-sethian or
        /// dijkstra.
        #[arg(long, default_value = "fast-marching")]
        geodesic: String,
        /// Explicit vertex pairs (0-based, as in the file) instead of a search: A:B,C:D.
        #[arg(long, value_delimiter = ',')]
        pairs: Vec<String>,
        /// Report file (default: OUTPUT with extension .weld.json).
        #[arg(long)]
        report: Option<PathBuf>,
    },
}

/// Runs the command the process's arguments name, printing an error (with its causes) and
/// failing where it fails.
pub fn main() -> ExitCode {
    match real_main() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn real_main() -> Result<ExitCode> {
    match Cli::parse().command {
        Command::Run {
            config,
            folders,
            threads,
            shard,
            describe_only,
            dataset_only,
            quiet,
        } => {
            set_threads(threads)?;
            let options = run_options(folders, quiet);
            if dataset_only {
                println!("{}", run::build_dataset(&config, &options)?);
                return Ok(ExitCode::SUCCESS);
            }
            if let Some(shard) = shard {
                let shard: shard::Shard = shard.parse()?;
                println!(
                    "{}",
                    run::run_shard(&config, &options, shard, describe_only)?
                );
                return Ok(ExitCode::SUCCESS);
            }
            print_results(&run::run(&config, &options)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Merge {
            config,
            tasks,
            folders,
            threads,
            quiet,
        } => {
            if tasks == 0 {
                anyhow::bail!("--tasks 0: a run is split into at least one shard");
            }
            set_threads(threads)?;
            let options = run::RunOptions {
                merge_of: Some(tasks),
                ..run_options(folders, quiet)
            };
            print_results(&run::run(&config, &options)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Slurm {
            config,
            tasks,
            folders,
            partition,
            time,
            cpus_per_task,
            mem,
            max_array_size,
            submit,
        } => {
            let options = slurm::SlurmOptions {
                tasks,
                partition,
                time,
                cpus_per_task,
                mem,
                max_array_size,
                submit,
            };
            print!(
                "{}",
                slurm::slurm(&config, &run_options(folders, true), &options)?
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Status { config, folders } => {
            print!("{}", run::status(&config, &run_options(folders, true))?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Pareto {
            config,
            pairs,
            method,
            label,
            no_morphs,
            folders,
            quiet,
        } => {
            let options = run_options(folders, quiet);
            let out = pareto::pareto(
                &config,
                &options,
                &pairs,
                method.as_deref(),
                label.as_deref(),
                !no_morphs,
            )?;
            println!("frontiers in {}", out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Plot { folder, quiet } => {
            let figures = run::plot(&folder, quiet)?;
            println!("{figures} figures drawn in {}", folder.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Inspect { files } => Ok(inspect(&files)),
        Command::Weld {
            input,
            output,
            n_welds,
            max_gap,
            min_geodesic,
            min_separation,
            geodesic,
            pairs,
            report,
        } => {
            let geodesic = geodesic::GeodesicMethod::from_name(&geodesic).ok_or_else(|| {
                anyhow::anyhow!(
                    "--geodesic {geodesic}: expected one of fast-marching, kimmel-sethian, dijkstra"
                )
            })?;
            let pairs = pairs
                .iter()
                .map(|p| parse_pair(p))
                .collect::<Result<Vec<_>>>()?;
            let params = datasets::WeldParams {
                n_welds,
                max_gap,
                min_geodesic,
                min_separation,
                pairs,
                geodesic,
            };
            weld(&input, &output, &params, report)?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Where a command keeps its results and finds its data.
#[derive(clap::Args)]
struct Folders {
    /// Folder for results and the cache (for shards, one that every node sees).
    #[arg(long, default_value = "results")]
    results: PathBuf,
    /// Folder holding the shape data (tosca/, sumner/); default $TISIM_DATA_DIR.
    #[arg(long)]
    data_dir: Option<PathBuf>,
}

/// The options of a command that runs a config: the data directory from the flag, else the
/// environment.
fn run_options(folders: Folders, quiet: bool) -> run::RunOptions {
    run::RunOptions {
        results_root: folders.results,
        data_dir: folders
            .data_dir
            .or_else(|| std::env::var_os("TISIM_DATA_DIR").map(PathBuf::from)),
        quiet,
        merge_of: None,
    }
}

/// Sizes the worker pool: `threads`, else the CPUs Slurm gave the task, else every core.
fn set_threads(threads: Option<usize>) -> Result<()> {
    let threads = match threads {
        Some(0) => anyhow::bail!("--threads 0: at least one worker thread is needed"),
        Some(n) => Some(n),
        None => match std::env::var("SLURM_CPUS_PER_TASK") {
            Ok(text) => Some(
                text.trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|&n| n > 0)
                    .with_context(|| {
                        format!("SLURM_CPUS_PER_TASK={text}: not a positive whole number")
                    })?,
            ),
            Err(_) => None,
        },
    };
    if let Some(threads) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .context("cannot set up worker threads")?;
    }
    Ok(())
}

fn print_results(out: &Path) {
    println!("results in {}", out.display());
    println!(
        "{}",
        std::fs::read_to_string(out.join("summary.md")).unwrap_or_default()
    );
}

fn inspect(files: &[PathBuf]) -> ExitCode {
    let mut failed = 0;
    for path in files {
        match mesh::read_mesh(path, &mesh::RepairOptions::default()) {
            Ok((m, report)) => {
                let counts = m.edge_counts();
                let bbox = m.bounding_box();
                println!("{}", path.display());
                println!(
                    "  read:        {} vertices, {} faces",
                    report.n_vertices_read, report.n_faces_read
                );
                println!(
                    "  mesh:        {} vertices, {} triangles, {} edges",
                    m.n_vertices(),
                    m.n_triangles(),
                    counts.n_edges
                );
                println!("  repairs:     {}", report.summary());
                println!("  components:  {}", m.connected_components().len());
                println!(
                    "  boundary:    {} edges; non-manifold: {} edges; Euler characteristic {}",
                    counts.n_boundary,
                    counts.n_nonmanifold,
                    m.euler_characteristic()
                );
                println!(
                    "  orientation: {} misoriented edges; signed volume {:.6} (positive: a closed mesh's triangles face outwards)",
                    counts.n_misoriented,
                    m.signed_volume()
                );
                println!(
                    "  area:        {:.6} (sqrt {:.4}); bounding-box diagonal {:.4}",
                    m.total_area(),
                    m.total_area().sqrt(),
                    bbox.diagonal()
                );
            }
            Err(e) => {
                failed += 1;
                println!("{}", path.display());
                println!("  error: {e}");
            }
        }
    }
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

fn parse_pair(text: &str) -> Result<(usize, usize)> {
    let (a, b) = text
        .split_once(':')
        .with_context(|| format!("--pairs: '{text}' is not of the form A:B"))?;
    let parse = |s: &str| {
        s.trim()
            .parse::<usize>()
            .with_context(|| format!("--pairs: '{s}' is not a vertex index"))
    };
    Ok((parse(a)?, parse(b)?))
}

fn weld(
    input: &Path,
    output: &Path,
    params: &datasets::WeldParams,
    report_path: Option<PathBuf>,
) -> Result<()> {
    let (m, repairs) = mesh::read_mesh(input, &mesh::RepairOptions::none())?;
    let (welded, report) =
        datasets::weld(&m, params).with_context(|| format!("welding {}", input.display()))?;
    mesh::write_mesh(&welded, output)?;
    let report_path = report_path.unwrap_or_else(|| output.with_extension("weld.json"));
    let json = serde_json::json!({
        "input": input.display().to_string(),
        "output": output.display().to_string(),
        "n_vertices": welded.n_vertices(),
        "size_sqrt_area": report.size,
        "requested": report.requested,
        "triangles_added": report.triangles_added,
        "candidates_checked": report.candidates_checked,
        "geodesic": params.geodesic.name(),
        "input_repairs": repairs.summary(),
        "pairs": report.pairs.iter().map(|p| serde_json::json!({
            "a": p.a, "b": p.b, "gap": p.gap,
            "geodesic_before": p.geodesic_before, "geodesic_after": p.geodesic_after,
        })).collect::<Vec<_>>(),
    });
    store::write_atomic(
        &report_path,
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    println!(
        "{}: {} of {} welds; wrote {} and {}",
        input.display(),
        report.pairs.len(),
        report.requested,
        output.display(),
        report_path.display()
    );
    for p in &report.pairs {
        println!(
            "  {} - {}: gap {:.4}, geodesic {:.4} -> {:.4}",
            p.a, p.b, p.gap, p.geodesic_before, p.geodesic_after
        );
    }
    Ok(())
}
