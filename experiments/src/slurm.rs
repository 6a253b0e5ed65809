//! `tisim slurm CONFIG --tasks N`: a sharded run as Slurm jobs. Four batch scripts go to
//! `RESULTS/NAME/slurm/`: a job that builds the data set (`--dataset-only`: reading and
//! welding the shapes, which every task needs, once rather than in each task at the same
//! time), an array that describes the shapes (`--describe-only`), an array that computes the
//! pairs (one task a shard), both of `N` tasks, and a merge job; with `--submit` they are
//! submitted, each stage depending on the one before with `afterany` (a failed task does not
//! leave the next stage pending forever: a task builds what it finds missing, and the merge
//! checks completeness and names the shards to rerun).
//!
//! Slurm caps an array's largest index (`MaxArraySize`, read from `scontrol show config`), so
//! a stage of more tasks is several arrays, each told its first shard by `TISIM_SHARD_OFFSET`.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, Result, bail};

use crate::config::Config;
use crate::methods;
use crate::run::RunOptions;
use crate::store::write_atomic;

/// The jobs' resources and the split.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// Shards (array tasks per stage).
    pub tasks: usize,
    /// `--partition`, or the cluster's default.
    pub partition: Option<String>,
    /// `--time` of each task.
    pub time: String,
    /// `--cpus-per-task` (the shard's worker threads).
    pub cpus_per_task: usize,
    /// `--mem` of each task.
    pub mem: String,
    /// The cluster's `MaxArraySize`, if known without asking `scontrol`.
    pub max_array_size: Option<usize>,
    /// Submit the jobs (else only write the scripts).
    pub submit: bool,
}

/// The stages, in order (each one's script is `STAGE.sbatch`): the data set, the describe
/// array, the pairs array and the merge.
const STAGES: [&str; 4] = ["dataset", "describe", "pairs", "merge"];

/// Whether a stage is an array of one task a shard (else a single job).
fn is_array(stage: &str) -> bool {
    matches!(stage, "describe" | "pairs")
}

/// Writes the scripts (and submits them with `submit`); what it did, as text.
pub fn slurm(config_path: &Path, run: &RunOptions, options: &SlurmOptions) -> Result<String> {
    if options.tasks == 0 {
        bail!("--tasks 0: a run is split into at least one shard");
    }
    if options.cpus_per_task == 0 {
        bail!("--cpus-per-task 0: a task needs at least one CPU");
    }
    check_directives(options)?;
    let config = Config::load(config_path)?;
    methods::build(&config.methods, config.seed)?;
    let absolute = |path: &Path, what: &str| {
        std::fs::canonicalize(path).with_context(|| format!("{what} {}", path.display()))
    };
    let config_file = absolute(config_path, "cannot find the config")?;
    std::fs::create_dir_all(&run.results_root)
        .with_context(|| format!("cannot create {}", run.results_root.display()))?;
    let results = absolute(&run.results_root, "cannot find the results folder")?;
    let data_dir = match &run.data_dir {
        Some(dir) if config.needs_data_dir() => Some(absolute(dir, "no data directory")?),
        _ => None,
    };
    let tisim = std::env::current_exe().context("cannot find the tisim binary")?;
    let max_array_size = match options.max_array_size {
        Some(0) => bail!("--max-array-size 0: Slurm arrays have at least one task"),
        Some(size) => size,
        None => max_array_size_of_cluster()?,
    };

    let dir = results.join(&config.name).join("slurm");
    std::fs::create_dir_all(dir.join("logs"))
        .with_context(|| format!("cannot create {}", dir.display()))?;
    let mut common = vec![
        config_file.display().to_string(),
        "--results".to_string(),
        results.display().to_string(),
        "-q".into(),
    ];
    if let Some(data) = &data_dir {
        common.extend(["--data-dir".into(), data.display().to_string()]);
    }
    // `$K` is the task's shard, which the script computes.
    let shard = ["--shard".to_string(), format!("\"$K/{}\"", options.tasks)];
    for stage in STAGES {
        let (command, extra): (&str, Vec<String>) = match stage {
            "dataset" => ("run", vec!["--dataset-only".into()]),
            "describe" => ("run", [&shard[..], &["--describe-only".into()]].concat()),
            "pairs" => ("run", shard.to_vec()),
            _ => ("merge", vec!["--tasks".into(), options.tasks.to_string()]),
        };
        let arguments: Vec<String> = std::iter::once(command.to_string())
            .chain(common.iter().cloned())
            .chain(extra)
            .collect();
        let script = batch_script(&config.name, stage, &dir, &tisim, &arguments, options);
        write_atomic(&dir.join(format!("{stage}.sbatch")), script.as_bytes())?;
    }

    let chunks = chunks(options.tasks, max_array_size);
    let submit_sh = submit_script(&dir, &chunks);
    write_atomic(&dir.join("submit.sh"), submit_sh.as_bytes())?;
    let mut text = format!(
        "{} shards in {} array(s) a stage (MaxArraySize {max_array_size}); scripts in {}: dataset.sbatch, describe.sbatch, pairs.sbatch, merge.sbatch, and submit.sh, which submits them in order\n",
        options.tasks,
        chunks.len(),
        dir.display()
    );
    if !options.submit {
        text.push_str(&format!(
            "submit with: bash {}\n",
            dir.join("submit.sh").display()
        ));
        return Ok(text);
    }
    let mut previous: Vec<String> = Vec::new();
    for stage in STAGES {
        let script = dir.join(format!("{stage}.sbatch"));
        let mut ids = Vec::new();
        let arrays: Vec<Option<(usize, usize)>> = if is_array(stage) {
            chunks.iter().copied().map(Some).collect()
        } else {
            vec![None]
        };
        for array in arrays {
            let mut args = vec!["--parsable".to_string()];
            if let Some((offset, len)) = array {
                args.push(format!("--array=0-{}", len - 1));
                args.push(format!("--export=ALL,TISIM_SHARD_OFFSET={offset}"));
            }
            if !previous.is_empty() {
                args.push(format!("--dependency=afterany:{}", previous.join(":")));
            }
            args.push(script.display().to_string());
            ids.push(sbatch(&args)?);
        }
        text.push_str(&format!("{stage}: job {}\n", ids.join(", ")));
        previous = ids;
    }
    text.push_str(&format!(
        "watch with: tisim status {} --results {}; logs in {}\n",
        config_file.display(),
        results.display(),
        dir.join("logs").display()
    ));
    Ok(text)
}

/// The options written into `#SBATCH` lines as they are: one word each, so that none can end
/// its line and add a directive or a command to the script.
fn check_directives(options: &SlurmOptions) -> Result<()> {
    let values = [
        ("--partition", options.partition.as_deref()),
        ("--time", Some(options.time.as_str())),
        ("--mem", Some(options.mem.as_str())),
    ];
    for (key, value) in values {
        let Some(value) = value else { continue };
        let fits = |c: char| c.is_ascii_alphanumeric() || "-_.:,+@=".contains(c);
        if value.is_empty() || !value.chars().all(fits) {
            bail!(
                "{key} {value:?}: must be one word of letters, digits and - _ . : , + @ =, as Slurm takes it"
            );
        }
    }
    Ok(())
}

/// The arrays of a stage of `tasks` shards: `(first shard - 1, tasks in the array)`, each with
/// its largest index below `max_array_size`.
fn chunks(tasks: usize, max_array_size: usize) -> Vec<(usize, usize)> {
    (0..tasks)
        .step_by(max_array_size)
        .map(|offset| (offset, max_array_size.min(tasks - offset)))
        .collect()
}

/// `'text'` for the shell.
fn quoted(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

fn batch_script(
    name: &str,
    stage: &str,
    dir: &Path,
    tisim: &Path,
    arguments: &[String],
    options: &SlurmOptions,
) -> String {
    let array = is_array(stage);
    let log = if array {
        format!("{stage}_%A_%a.out")
    } else {
        format!("{stage}_%j.out")
    };
    let mut text = format!(
        "#!/bin/bash\n#SBATCH --job-name=tisim-{name}-{stage}\n#SBATCH --output={}\n#SBATCH --cpus-per-task={}\n#SBATCH --mem={}\n#SBATCH --time={}\n",
        dir.join("logs").join(log).display(),
        options.cpus_per_task,
        options.mem,
        options.time
    );
    if let Some(partition) = &options.partition {
        text.push_str(&format!("#SBATCH --partition={partition}\n"));
    }
    text.push_str(
        "# Written by `tisim slurm`; submit.sh submits the stages in order.\nset -euo pipefail\n",
    );
    if array {
        text.push_str("# Shard K of the run is this array's task plus the array's offset (arrays are split at MaxArraySize).\nK=$(( SLURM_ARRAY_TASK_ID + ${TISIM_SHARD_OFFSET:-0} + 1 ))\n");
    }
    let args: Vec<String> = arguments
        .iter()
        .map(|a| {
            if a.starts_with('"') {
                a.clone()
            } else {
                quoted(a)
            }
        })
        .collect();
    text.push_str(&format!(
        "exec {} {}\n",
        quoted(&tisim.display().to_string()),
        args.join(" ")
    ));
    text
}

/// A shell script that submits the stages in order, as `--submit` does.
fn submit_script(dir: &Path, chunks: &[(usize, usize)]) -> String {
    let mut text = String::from(
        "#!/bin/bash\n# Submits the data set job, the describe arrays after it, the pairs arrays after them and the merge after those (afterany: the merge names shards that failed).\nset -euo pipefail\nsubmit() { local id; id=$(sbatch --parsable \"$@\") || { echo \"sbatch $* failed\" >&2; exit 1; }; [ -n \"$id\" ] || { echo \"sbatch $* gave no job id\" >&2; exit 1; }; echo \"${id%%;*}\"; }\n",
    );
    let dataset = quoted(&dir.join("dataset.sbatch").display().to_string());
    text.push_str(&format!(
        "after=\":$(submit {dataset})\"\necho \"dataset: job ${{after#:}}\"\n"
    ));
    for stage in ["describe", "pairs"] {
        let script = quoted(&dir.join(format!("{stage}.sbatch")).display().to_string());
        text.push_str("ids=\n");
        for &(offset, len) in chunks {
            text.push_str(&format!(
                "ids=\"$ids:$(submit --array=0-{} --export=ALL,TISIM_SHARD_OFFSET={offset} ${{after:+--dependency=afterany$after}} {script})\"\n",
                len - 1
            ));
        }
        text.push_str(&format!("echo \"{stage}: jobs ${{ids#:}}\"\nafter=$ids\n"));
    }
    let merge = quoted(&dir.join("merge.sbatch").display().to_string());
    text.push_str(&format!(
        "echo \"merge: job $(submit --dependency=afterany$after {merge})\"\n"
    ));
    text
}

/// Submits one job; its id.
fn sbatch(args: &[String]) -> Result<String> {
    let output = Command::new("sbatch")
        .args(args)
        .output()
        .context("cannot run sbatch (is Slurm installed here?)")?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        bail!(
            "sbatch {} failed ({}): {}",
            args.join(" "),
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    // `--parsable` prints `ID` or `ID;CLUSTER`.
    let id = stdout.trim().split(';').next().unwrap_or_default();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!(
            "sbatch {} gave no job id: '{}'",
            args.join(" "),
            stdout.trim()
        );
    }
    Ok(id.to_string())
}

/// `MaxArraySize` from `scontrol show config`.
fn max_array_size_of_cluster() -> Result<usize> {
    let output = Command::new("scontrol")
        .args(["show", "config"])
        .output()
        .context("cannot run `scontrol show config` to read MaxArraySize: give --max-array-size")?;
    if !output.status.success() {
        bail!(
            "`scontrol show config` failed ({}): give --max-array-size",
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    parse_max_array_size(&String::from_utf8_lossy(&output.stdout))
        .context("`scontrol show config` names no MaxArraySize: give --max-array-size")
}

fn parse_max_array_size(text: &str) -> Option<usize> {
    text.lines().find_map(|line| {
        let (key, value) = line.split_once('=')?;
        (key.trim() == "MaxArraySize")
            .then(|| value.trim().parse().ok())
            .flatten()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_stay_below_the_largest_index() {
        assert_eq!(chunks(4, 5), [(0, 4)]);
        assert_eq!(chunks(5, 5), [(0, 5)]);
        assert_eq!(chunks(12, 5), [(0, 5), (5, 5), (10, 2)]);
        assert_eq!(chunks(1, 1001), [(0, 1)]);
    }

    #[test]
    fn max_array_size_is_read_from_scontrol() {
        let text = "MaxArraySize            = 5\nMaxJobCount             = 10000\n";
        assert_eq!(parse_max_array_size(text), Some(5));
        assert_eq!(parse_max_array_size("MaxJobCount = 3\n"), None);
    }

    #[test]
    fn directives_are_one_word() {
        let options = |partition: &str, time: &str, mem: &str| SlurmOptions {
            tasks: 2,
            partition: Some(partition.into()),
            time: time.into(),
            cpus_per_task: 2,
            mem: mem.into(),
            max_array_size: None,
            submit: false,
        };
        assert!(check_directives(&options("short,long", "1-00:00:00", "4G")).is_ok());
        for (bad, key) in [
            (options("a\necho hi", "1:00", "4G"), "--partition"),
            (options("a", "1:00 #", "4G"), "--time"),
            (options("a", "1:00", ""), "--mem"),
        ] {
            let error = check_directives(&bad).unwrap_err().to_string();
            assert!(error.starts_with(key), "{error}");
        }
    }

    #[test]
    fn paths_are_quoted_for_the_shell() {
        assert_eq!(quoted("/a b/it's"), r"'/a b/it'\''s'");
    }
}
