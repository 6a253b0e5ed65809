//! Helpers the runner's integration tests share (each test file uses some of them).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A fresh, empty folder for one test: `tisim-GROUP-NAME-PID` in the temporary folder.
pub fn temp_dir(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tisim-{group}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `tisim ARGS` in `dir` as a new user would run it (no data directory or Slurm allocation
/// from the environment), its output captured.
pub fn tisim_command(dir: &Path, args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_tisim"));
    command
        .args(args)
        .current_dir(dir)
        .env_remove("TISIM_DATA_DIR")
        .env_remove("SLURM_CPUS_PER_TASK")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    command
}

/// Every file under `folder/distances`, by name, with its bytes.
pub fn distance_files(folder: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(folder.join("distances"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    files.sort();
    files
}

/// The run's `manifest.json`.
pub fn manifest(folder: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(folder.join("manifest.json")).unwrap()).unwrap()
}
