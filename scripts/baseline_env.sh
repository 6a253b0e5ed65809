#!/usr/bin/env bash
# The Python package of a reference revision in an environment of its own, for
# `scripts/cost_table.py --baseline`: a git worktree of REVISION at target/baseline-REV/tree,
# built into its own target folder and installed into target/baseline-REV/venv, whose Python it
# prints last. Issue 45's targets are timed against the fast marching of the revision before it
# (4ce3d36), so that a faster field cannot make the methods look slower.
#
#     scripts/baseline_env.sh 4ce3d36
set -euo pipefail
cd "$(dirname "$0")/.."
revision=$(git rev-parse --short "${1:?usage: scripts/baseline_env.sh REVISION}")
dir="$PWD/target/baseline-$revision"
if [ ! -d "$dir/tree" ]; then
  git worktree add --detach "$dir/tree" "$revision" >&2
fi
if [ ! -x "$dir/venv/bin/maturin" ]; then
  "${PYTHON:-python3}" -m venv "$dir/venv"
  "$dir/venv/bin/pip" install --quiet --upgrade pip
  "$dir/venv/bin/pip" install --quiet "maturin>=1.9.4,<2" numpy
fi
(
  cd "$dir/tree"
  PATH="$dir/venv/bin:$PATH" CARGO_TARGET_DIR="$dir/target" \
    "$dir/venv/bin/pip" install --quiet --no-build-isolation ./python >&2
)
echo "$dir/venv/bin/python"
