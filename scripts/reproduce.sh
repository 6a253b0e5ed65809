#!/usr/bin/env bash
# Reproduces every result committed under results/ (see results/README.md): the paper's three
# experiments at unit area and in TOSCA units, and the generated world of the default config.
# With a warm cache (results/cache/) it finishes in seconds and leaves the committed files
# unchanged apart from timings and the git revision in manifests; from a cold cache it takes
# hours on 2 cores (results/README.md lists the time of each run).
#   TISIM_DATA_DIR=../shared/data scripts/reproduce.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export TISIM_DATA_DIR="${TISIM_DATA_DIR:-$(cd .. && pwd)/shared/data}"
RESULTS="${RESULTS:-results}"

cargo build --release --locked -p tisim
tisim() { target/release/tisim "$@" --results "$RESULTS"; }

# The default config: the generated world, no download.
tisim run configs/default.toml

# Experiments 2 and 3 (sections 5.2-5.3): recognition, at unit area and in TOSCA units.
tisim run configs/paper-recognition-area.toml
tisim run configs/paper-recognition-area-males.toml   # david and michael as one class: seconds
tisim run configs/paper-recognition-units.toml
# The larger benchmark: every TOSCA class and both Sumner sets, with welds (about two hours
# cold beyond the paper set's pairs, which it takes from that run's records).
tisim run configs/benchmark-area.toml
# The joint distance's ablations (lambda, scalarisation, symmetrisation): seconds, from the
# records of paper-recognition-area.
tisim run configs/paper-ablations-area.toml
# Sample counts, the sampling's geodesic solver, GMDS's norm and the joint distance's variants,
# on a 28-shape subset (about an hour cold; the members at the paper's sampling read the
# recognition run's records).
tisim run configs/paper-sweeps-area.toml

# Experiment 1 (section 5.1): Pareto frontiers against michael0, the paper's three probes and
# then five poses of each human and every gorilla.
POSES=michael1:michael0,michael2:michael0,michael3:michael0,michael4:michael0,michael5:michael0
POSES=$POSES,victoria1:michael0,victoria2:michael0,victoria4:michael0,victoria7:michael0,victoria10:michael0
POSES=$POSES,gorilla1:michael0,gorilla5:michael0,gorilla8:michael0,gorilla14:michael0
for scale in area units; do
  tisim pareto "configs/paper-pareto-$scale.toml" --pairs michael1:michael0,victoria0:michael0,gorilla1:michael0
  tisim pareto "configs/paper-pareto-$scale.toml" --label poses --no-morphs --pairs "$POSES"
done
