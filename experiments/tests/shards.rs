//! A run split into shards (`tisim run --shard K/N`), run as processes at the same time, one of
//! them killed part-way and rerun, then merged: the distance files are byte for byte those of
//! the run on one machine.

mod common;

use std::path::Path;
use std::process::{Child, Output};
use std::time::{Duration, Instant};

use common::{distance_files, manifest, temp_dir, tisim_command};

/// Every kind of method on the generated world, small (its comments say why it is as it is).
const EVERY_KIND: &str = include_str!("fixtures/every-kind.toml");

fn output(dir: &Path, args: &[&str]) -> Output {
    tisim_command(dir, args).output().unwrap()
}

fn run_ok(dir: &Path, args: &[&str]) -> String {
    let out = output(dir, args);
    assert!(
        out.status.success(),
        "tisim {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn shard_args(k: usize, n: usize) -> Vec<String> {
    [
        "run",
        "c.toml",
        "--results",
        "sharded",
        "-q",
        "--threads",
        "1",
        "--shard",
        &format!("{k}/{n}"),
    ]
    .map(String::from)
    .to_vec()
}

fn spawn(dir: &Path, args: &[String]) -> Child {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    tisim_command(dir, &args).spawn().unwrap()
}

fn wait_ok(child: Child, what: &str) -> String {
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Records in the checkpoints of shard `tag` (`2of3`), over every method.
fn checkpointed(cache: &Path, tag: &str) -> usize {
    std::fs::read_dir(cache.join("checkpoints"))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .ends_with(&format!("-{tag}.pairs"))
        })
        .map(|e| {
            std::fs::read_to_string(e.path())
                .map(|t| t.lines().count().saturating_sub(1))
                .unwrap_or(0)
        })
        .sum()
}

#[test]
fn three_shards_one_killed_and_rerun_merge_to_the_files_of_one_run() {
    let dir = temp_dir("shards", "three");
    std::fs::write(dir.join("c.toml"), EVERY_KIND).unwrap();
    run_ok(&dir, &["run", "c.toml", "--results", "whole", "-q"]);
    let whole = distance_files(&dir.join("whole/every-kind"));
    assert_eq!(
        whole.len(),
        14,
        "five methods, two of them directed, as csv and npy"
    );
    // A third start: status counts the two cached starts' records among the joint's pairs.
    let joint_pairs = manifest(&dir.join("whole/every-kind"))["methods"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "joint")
        .map(|m| m["pairs"]["total"].as_u64().unwrap())
        .unwrap();
    let three_starts = EVERY_KIND.replace(
        "init = [\"icp\", \"gmds\"]",
        "init = [\"icp\", \"gmds\", \"identity\"]",
    );
    std::fs::write(dir.join("three-starts.toml"), three_starts).unwrap();
    let status = run_ok(&dir, &["status", "three-starts.toml", "--results", "whole"]);
    let expected = format!(
        "joint: {joint_pairs} of {} pairs in the cache, 0 in finished shards' records",
        joint_pairs / 2 * 3
    );
    assert!(status.contains(&expected), "{expected}:\n{status}");

    // The describe stage: each shape described by one shard.
    let describing: Vec<Child> = (1..=3)
        .map(|k| {
            let mut args = shard_args(k, 3);
            args.push("--describe-only".into());
            spawn(&dir, &args)
        })
        .collect();
    for (k, child) in describing.into_iter().enumerate() {
        let said = wait_ok(child, &format!("describe stage of shard {}", k + 1));
        assert!(said.contains("described its shapes"), "{said}");
    }

    // The pairs: three shards at once, the second killed once its checkpoint holds ICP records
    // (its first method: 60 pairs, checkpointed 16 at a time).
    let cache = dir.join("sharded/cache");
    let first = spawn(&dir, &shard_args(1, 3));
    let mut second = spawn(&dir, &shard_args(2, 3));
    let third = spawn(&dir, &shard_args(3, 3));
    let deadline = Instant::now() + Duration::from_secs(600);
    let killed = loop {
        if second.try_wait().unwrap().is_some() {
            break false;
        }
        if checkpointed(&cache, "2of3") > 0 {
            second.kill().unwrap();
            second.wait().unwrap();
            break true;
        }
        assert!(Instant::now() < deadline, "shard 2 made no progress");
        std::thread::sleep(Duration::from_millis(2));
    };
    assert!(killed, "shard 2 finished before it could be killed");
    let said = wait_ok(first, "shard 1");
    assert!(said.contains("joint: "), "{said}");
    wait_ok(third, "shard 3");

    // What the cache says now, and a merge that refuses to write a partial result.
    let status = run_ok(&dir, &["status", "c.toml", "--results", "sharded"]);
    assert!(
        status.contains("split into 3 shards: finished 1, 3; failed none; started, not finished (running or killed) 2; not started none"),
        "{status}"
    );
    let merge = [
        "merge",
        "c.toml",
        "--tasks",
        "3",
        "--results",
        "sharded",
        "-q",
    ];
    let refused = output(&dir, &merge);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success());
    assert!(
        stderr.contains("shards 2 of 3 have not finished it") && stderr.contains("--shard K/3"),
        "{stderr}"
    );

    // Shard 2 again: it resumes from its checkpoints.
    let again = run_ok(
        &dir,
        &shard_args(2, 3)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(again.contains("from its checkpoint"), "{again}");
    let icp = again
        .lines()
        .find(|l| l.trim_start().starts_with("icp: "))
        .unwrap();
    let resumed: usize = icp
        .split(" computed, ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next()?.parse().ok())
        .unwrap();
    assert!(resumed >= 16, "shard 2 resumed no ICP pair: {again}");
    let status = run_ok(&dir, &["status", "c.toml", "--results", "sharded"]);
    assert!(status.contains("finished 1, 2, 3;"), "{status}");

    run_ok(&dir, &merge);
    let merged = dir.join("sharded/every-kind");
    assert_eq!(distance_files(&merged), whole, "byte for byte");
    for method in manifest(&merged)["methods"].as_array().unwrap() {
        let pairs = &method["pairs"];
        assert_eq!(pairs["computed"], 0, "the merge computed pairs: {method}");
        assert_eq!(pairs["from_shards"], pairs["total"], "{method}");
        // The merge computed nothing, yet has the costs the shards kept with their records:
        // every describe's, and every pair's but those shard 2 resumed (their cost was the
        // killed run's).
        let cost = &method["cost"];
        assert_eq!(
            cost["describe"]["known"], cost["describe"]["items"],
            "{method}"
        );
        let unknown = if method["name"] == "icp" { resumed } else { 0 };
        let (known, items) = (&cost["pairs"]["known"], &cost["pairs"]["items"]);
        assert_eq!(
            known.as_u64().unwrap() + unknown as u64,
            items.as_u64().unwrap(),
            "{method}"
        );
    }
}

/// The cache folders a run of `EVERY_KIND` leaves, other than shape descriptions.
const NOT_DESCRIPTIONS: [&str; 7] = [
    "describe-costs",
    "pair-costs",
    "pairs",
    "pairs-index",
    "pairs-shapes",
    "weld",
    "weld-shortening",
];

fn cache_folders(cache: &Path) -> Vec<String> {
    let mut folders: Vec<String> = std::fs::read_dir(cache)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    folders.sort();
    folders
}

/// A merge describes no shape: one that lacks pairs names the shards before describing
/// anything and writes no file, and one whose pairs are all there reads no description (on
/// the paper's set, the GMDS models alone are 8 MB a shape).
#[test]
fn a_merge_describes_nothing_and_a_refused_one_writes_nothing() {
    let dir = temp_dir("shards", "descriptions");
    std::fs::write(dir.join("c.toml"), EVERY_KIND).unwrap();
    let merge = ["merge", "c.toml", "--tasks", "3", "--results", "r", "-q"];
    let refused = output(&dir, &merge);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success());
    assert!(
        stderr.contains("the merge wrote nothing")
            && stderr.contains("shards 1, 2, 3 of 3 have not finished"),
        "{stderr}"
    );
    let folder = dir.join("r/every-kind");
    assert!(
        !folder.exists() || std::fs::read_dir(&folder).unwrap().next().is_none(),
        "a refused merge wrote to {}",
        folder.display()
    );
    let cache = dir.join("r/cache");
    assert_eq!(
        cache_folders(&cache),
        ["weld", "weld-shortening"],
        "described shapes"
    );

    run_ok(&dir, &["run", "c.toml", "--results", "r", "-q"]);
    let whole = distance_files(&dir.join("r/every-kind"));
    let descriptions: Vec<String> = cache_folders(&cache)
        .into_iter()
        .filter(|f| !NOT_DESCRIPTIONS.contains(&f.as_str()))
        .collect();
    assert!(descriptions.len() >= 5, "{descriptions:?}");
    for folder in &descriptions {
        std::fs::remove_dir_all(cache.join(folder)).unwrap();
    }
    run_ok(&dir, &merge);
    assert_eq!(distance_files(&dir.join("r/every-kind")), whole);
    assert_eq!(cache_folders(&cache), NOT_DESCRIPTIONS, "described shapes");
}

#[test]
fn shard_specs_are_checked_and_an_empty_shard_says_so() {
    let dir = temp_dir("shards", "specs");
    std::fs::write(dir.join("c.toml"), EVERY_KIND).unwrap();
    for bad in ["0/4", "5/4", "a/b", "3"] {
        let out = output(&dir, &["run", "c.toml", "--shard", bad, "-q"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{bad} accepted");
        assert!(stderr.contains(&format!("--shard {bad}:")), "{stderr}");
    }
    // 14 shapes make 91 pairs: shard 150 of 200 owns none.
    let said = run_ok(
        &dir,
        &[
            "run",
            "c.toml",
            "--results",
            "r",
            "-q",
            "--shard",
            "150/200",
        ],
    );
    assert!(said.contains("shard 150/200 owns no pairs"), "{said}");
    assert!(
        !dir.join("r/every-kind").exists(),
        "a shard writes no results"
    );
}

/// The scripts `tisim slurm` writes, run by bash as Slurm would run each array task (its
/// `SLURM_ARRAY_TASK_ID`, and the offset that `submit.sh` exports), merge to the distances of
/// one run; `submit.sh` splits each stage at the array size.
#[test]
fn the_slurm_scripts_run_as_an_array_would() {
    let dir = temp_dir("shards", "scripts");
    let config = r#"
name = "scripts"
[dataset]
kind = "generated"
n_poses = 2
grid_step = 0.08
[preprocess]
components = "keep-largest"
[welding]
max_gap = 0.1
[[methods]]
kind = "icp"
n_samples = 80
[[methods]]
kind = "d2"
n_samples = 256
n_pairs = 5000
[output]
plots = false
"#;
    std::fs::write(dir.join("c.toml"), config).unwrap();
    run_ok(&dir, &["run", "c.toml", "--results", "whole", "-q"]);
    let said = run_ok(
        &dir,
        &[
            "slurm",
            "c.toml",
            "--tasks",
            "5",
            "--max-array-size",
            "2",
            "--results",
            "cluster",
        ],
    );
    assert!(said.contains("5 shards in 3 array(s) a stage"), "{said}");
    let scripts = dir.join("cluster/scripts/slurm");
    let submit = std::fs::read_to_string(scripts.join("submit.sh")).unwrap();
    for stage in ["describe", "pairs"] {
        for (array, offset) in [("0-1", 0), ("0-1", 2), ("0-0", 4)] {
            let line = format!("--array={array} --export=ALL,TISIM_SHARD_OFFSET={offset} ");
            assert!(
                submit
                    .lines()
                    .any(|l| l.contains(&line) && l.contains(&format!("{stage}.sbatch"))),
                "{stage}, {line}: {submit}"
            );
        }
    }
    assert!(submit.contains("--dependency=afterany$after"), "{submit}");
    let dataset = submit
        .lines()
        .position(|l| l.contains("dataset.sbatch"))
        .unwrap();
    let describe = submit
        .lines()
        .position(|l| l.contains("describe.sbatch"))
        .unwrap();
    assert!(
        dataset < describe && !submit.lines().nth(dataset).unwrap().contains("--array"),
        "the data set is one job, submitted first: {submit}"
    );

    let bash = |script: &str, task: Option<(usize, usize)>| {
        let mut command = std::process::Command::new("bash");
        command
            .arg(scripts.join(script))
            .current_dir(&dir)
            .env_remove("TISIM_DATA_DIR")
            .env_remove("SLURM_CPUS_PER_TASK");
        if let Some((offset, id)) = task {
            command
                .env("TISIM_SHARD_OFFSET", offset.to_string())
                .env("SLURM_ARRAY_TASK_ID", id.to_string());
        }
        let out = command.output().unwrap();
        assert!(
            out.status.success(),
            "{script} {task:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    // The data set job welds the shapes once; the tasks after it find the welds in the cache.
    bash("dataset.sbatch", None);
    let welds = std::fs::read_dir(dir.join("cluster/cache/weld"))
        .unwrap()
        .count();
    assert!(welds > 0, "the data set job left no weld records");
    for stage in ["describe.sbatch", "pairs.sbatch"] {
        for task in [(0, 0), (0, 1), (2, 0), (2, 1), (4, 0)] {
            bash(stage, Some(task));
        }
    }
    bash("merge.sbatch", None);
    let merged = dir.join("cluster/scripts");
    assert_eq!(
        distance_files(&merged),
        distance_files(&dir.join("whole/scripts"))
    );
    for method in manifest(&merged)["methods"].as_array().unwrap() {
        assert_eq!(method["pairs"]["computed"], 0, "{method}");
    }
}
