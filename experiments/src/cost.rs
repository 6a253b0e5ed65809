//! What a method's records cost to compute, kept in the cache beside them, so that a warm
//! rerun, a merge of shards or a run on another shape set still says what the method costs.
//!
//! A cost is counted in *core-seconds*: a stage's wall seconds times the worker threads it ran
//! on, the share of a machine it held (what a cluster allocation is charged, and what
//! `scripts/cluster_estimate.py` scales). Each part of a cost names the code and the machine
//! that spent it: the build's git revision, the worker threads and the machine's cores.
//!
//! Entries: `describe-costs/DESCRIPTION_KEY` (one shape's description: the describe stage's
//! core-seconds shared evenly among the shapes it described) and `pair-costs/RECORDS_KEY` (a
//! finished entry of pair records, a whole run's or a shard's: the pairs whose cost is known
//! and their core-seconds). Both are JSON.

use serde::{Deserialize, Serialize};

use crate::store::Cache;

/// The cost of some items (descriptions or pairs), by the runs that computed them.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    /// One entry per code revision and machine that computed some of the items.
    pub runs: Vec<RunCost>,
}

/// What one kind of run (one revision on one kind of machine) spent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunCost {
    /// The git revision of the build that computed them ([`crate::revision`]).
    pub revision: String,
    /// Whether that build had uncommitted changes (`None`: unknown).
    pub modified: Option<bool>,
    /// The worker threads it ran on.
    pub threads: usize,
    /// The machine's cores.
    pub cores: usize,
    /// Descriptions or pairs computed.
    pub items: f64,
    /// Their core-seconds.
    pub core_seconds: f64,
}

impl RunCost {
    fn same_run(&self, other: &RunCost) -> bool {
        (&self.revision, self.modified, self.threads, self.cores)
            == (&other.revision, other.modified, other.threads, other.cores)
    }
}

impl Cost {
    /// `items` computed by this process in `wall_seconds` on rayon's current pool.
    pub fn measured(items: usize, wall_seconds: f64) -> Cost {
        if items == 0 {
            return Cost::default();
        }
        let threads = rayon::current_num_threads();
        Cost {
            runs: vec![RunCost {
                revision: crate::revision::GIT_REVISION.to_string(),
                modified: crate::revision::git_modified(),
                threads,
                cores: std::thread::available_parallelism().map_or(threads, |n| n.get()),
                items: items as f64,
                core_seconds: wall_seconds * threads as f64,
            }],
        }
    }

    /// Both costs together (the runs of one revision on one kind of machine added up).
    pub fn plus(mut self, other: &Cost) -> Cost {
        for run in &other.runs {
            match self.runs.iter_mut().find(|r| r.same_run(run)) {
                Some(mine) => {
                    mine.items += run.items;
                    mine.core_seconds += run.core_seconds;
                }
                None => self.runs.push(run.clone()),
            }
        }
        self
    }

    /// The cost of `items` of these, at each run's own rate per item (a share of another
    /// entry's records), or all of it when `items` is as many or more.
    pub fn share(&self, items: usize) -> Cost {
        let total = self.items();
        if total <= items as f64 {
            return self.clone();
        }
        let fraction = items as f64 / total;
        Cost {
            runs: self
                .runs
                .iter()
                .map(|r| RunCost {
                    items: r.items * fraction,
                    core_seconds: r.core_seconds * fraction,
                    ..r.clone()
                })
                .collect(),
        }
    }

    /// The items whose cost is known.
    pub fn items(&self) -> f64 {
        self.runs.iter().map(|r| r.items).sum()
    }

    /// Their core-seconds.
    pub fn core_seconds(&self) -> f64 {
        self.runs.iter().map(|r| r.core_seconds).sum()
    }

    /// Core-seconds an item, where any item's cost is known.
    pub fn per_item(&self) -> Option<f64> {
        let items = self.items();
        (items > 0.0).then(|| self.core_seconds() / items)
    }

    /// The entry `kind/key` of the cache, or no cost where there is none (records or
    /// descriptions computed before costs were kept, or by the Python bindings one at a time)
    /// or it is damaged (which the cache reports, and forgets: no stage recomputes a cost).
    pub fn read(cache: &Cache, kind: &str, key: &str) -> Cost {
        cache
            .get_or_forget(kind, key, |bytes| serde_json::from_slice(bytes).ok())
            .unwrap_or_default()
    }

    /// Keeps the cost as the entry `kind/key` (none for no cost).
    pub fn write(&self, cache: &Cache, kind: &str, key: &str) -> anyhow::Result<()> {
        if self.runs.is_empty() {
            return Ok(());
        }
        cache.put(kind, key, &serde_json::to_vec(self)?)
    }

    /// The manifest's account of `total` items of which these are the known: the known count,
    /// core-seconds in all and an item, and each run's part.
    pub fn report(&self, total: usize) -> serde_json::Value {
        serde_json::json!({
            "items": total,
            "known": self.items().round() as usize,
            "core_seconds": self.core_seconds(),
            "core_seconds_each": self.per_item(),
            "runs": self.runs,
        })
    }
}

/// Where a describe's cost is kept: beside the description of the same key.
pub const DESCRIBE_COSTS: &str = "describe-costs";
/// Where a finished entry of pair records keeps its cost: under the records' key.
pub const PAIR_COSTS: &str = "pair-costs";

#[cfg(test)]
mod tests {
    use super::*;

    fn run(revision: &str, items: f64, core_seconds: f64) -> RunCost {
        RunCost {
            revision: revision.into(),
            modified: Some(false),
            threads: 2,
            cores: 2,
            items,
            core_seconds,
        }
    }

    #[test]
    fn costs_add_up_by_run_and_share_at_each_runs_rate() {
        let a = Cost {
            runs: vec![run("a", 10.0, 20.0)],
        };
        let b = Cost {
            runs: vec![run("a", 10.0, 40.0), run("b", 5.0, 5.0)],
        };
        let both = a.clone().plus(&b);
        assert_eq!(both.runs, [run("a", 20.0, 60.0), run("b", 5.0, 5.0)]);
        assert_eq!(both.items(), 25.0);
        assert_eq!(both.per_item(), Some(65.0 / 25.0));
        let part = both.share(5);
        assert_eq!(part.runs, [run("a", 4.0, 12.0), run("b", 1.0, 1.0)]);
        assert_eq!(both.share(30), both, "more than there are: all of it");
        assert_eq!(Cost::default().per_item(), None);
    }

    #[test]
    fn a_measured_cost_names_this_build_and_its_threads() {
        let cost = Cost::measured(4, 3.0);
        let threads = rayon::current_num_threads();
        assert_eq!(cost.items(), 4.0);
        assert_eq!(cost.core_seconds(), 3.0 * threads as f64);
        assert_eq!(cost.runs[0].revision, crate::revision::GIT_REVISION);
        assert!(Cost::measured(0, 1.0).runs.is_empty());
    }

    #[test]
    fn costs_round_trip_through_the_cache() {
        let cache = Cache::in_memory();
        // 130.65331632653061 is one that serde_json's default float parser reads one unit in
        // the last place low: a warm rerun's costs would differ from the cold run's.
        let cost = Cost {
            runs: vec![run("a", 3.0, 1.5), run("b", 7.0, 130.65331632653061)],
        };
        cost.write(&cache, PAIR_COSTS, "key").unwrap();
        assert_eq!(Cost::read(&cache, PAIR_COSTS, "key"), cost);
        assert_eq!(Cost::read(&cache, PAIR_COSTS, "other"), Cost::default());
    }
}
