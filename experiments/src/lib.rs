//! `tisim`: topology-invariant similarity of nonrigid shapes, from one command (the runner).
//!
//! The library holds the runner; the binary (`src/main.rs`) calls [`cli::main`]. [`api`] gives
//! other front ends (the Python bindings) the runner's methods on shapes in memory.
//!
//! - `tisim run CONFIG`: build the data set a TOML config names (welded variants included),
//!   compute every method's distance matrix, and write results, MDS maps and ROC curves.
//! - `tisim pareto CONFIG --pairs PROBE:MODEL,... [--label L]`: the joint distance's Pareto frontiers of
//!   named pairs, with the deformed probe at every λ (meshes and pictures).
//! - `tisim run CONFIG --shard K/N`, `tisim merge CONFIG --tasks N`, `tisim status CONFIG`: the
//!   same run split over processes or cluster nodes, merged into the same results;
//!   `tisim slurm CONFIG --tasks N [--submit]`: that split as Slurm array jobs.
//! - `tisim inspect FILE...`: what the mesh layer reads from each file.
//! - `tisim weld IN OUT`: write a welded variant and its report.

#![allow(clippy::print_stdout, clippy::print_stderr)]

pub mod api;
pub mod cli;
mod codec;
mod config;
mod cost;
mod dataset;
#[cfg(test)]
mod golden;
mod methods;
mod outputs;
mod pair_library;
mod pairwise;
mod pareto;
mod plots;
mod progress;
pub mod revision;
mod run;
mod shard;
mod slurm;
mod store;
