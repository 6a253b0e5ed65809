#!/usr/bin/env bash
# The Python package from scratch, as a newcomer installs it: a fresh virtual environment
# (target/python-venv) with maturin, pytest and numpy from the Python registry, `pip install
# ./python` (which builds the native module in the release profile, sharing the workspace's
# build), then the test suite, with the tisim command it compares against ($TISIM_BIN, as
# .ci/run sets it to the test build's, else built here).
#
# `scripts/python-check.sh environment` makes the environment and stops, and
# `scripts/python-check.sh package` does the rest in the environment made before: `.ci/run`
# makes it beside its build, since that part is mostly waiting on the network.
set -euo pipefail
cd "$(dirname "$0")/.."

phase=${1:-all}
case $phase in
  all | environment | package) ;;
  *) echo "python-check: unknown phase '$phase' (all, environment or package)" >&2; exit 2 ;;
esac
python=${PYTHON:-python3}
venv=target/python-venv
if [ "$phase" != package ]; then
  rm -rf "$venv"
  "$python" -m venv "$venv"
  "$venv/bin/pip" install --quiet --upgrade pip
  "$venv/bin/pip" install --quiet "maturin>=1.9.4,<2" "pytest>=7" numpy
  [ "$phase" != environment ] || exit 0
elif [ ! -x "$venv/bin/maturin" ]; then
  echo "python-check: no environment at $venv: run scripts/python-check.sh environment first" >&2
  exit 1
fi
# maturin from the environment above rather than a second, isolated copy of it (its Python
# hook runs the `maturin` program, so the environment's bin/ goes first on PATH).
PATH="$PWD/$venv/bin:$PATH" "$venv/bin/pip" install --quiet --no-build-isolation ./python
if [ -z "${TISIM_BIN:-}" ]; then
  cargo build --release --locked -p tisim
  TISIM_BIN="$PWD/target/release/tisim"
fi
# From the repository's root, so `import tisim` finds the installed package, not python/tisim.
TISIM_BIN="$TISIM_BIN" TISIM_REQUIRE_CLI=1 "$venv/bin/pytest" -q python/tests
