#!/usr/bin/env bash
# A real Slurm on this machine, and a config run on it as a sharded array job.
#
# Installs Debian's slurm-wlm and munge (as root; there is no systemd), writes a one-node
# slurm.conf sized by `slurmd -C` with a small MaxArraySize, starts munged, slurmctld and
# slurmd, submits the config with `tisim slurm --submit` as more tasks than one array may hold,
# waits for the merge, and compares every file under distances/ with a run on this machine,
# byte for byte. `.ci/run` runs it. Exits non-zero, saying why, if any step fails.
#
# The config is experiments/tests/fixtures/every-kind.toml: every kind of method on the
# generated world, in seconds (CONFIG=configs/default.toml checks the same in a few minutes).
#
# Environment: CONFIG, TASKS (shards, default 7), MAX_ARRAY_SIZE (default 3), KEEP=1 leaves the
# daemons running and the work folder in place; INSTALL_ONLY=1 installs the packages and stops
# (`.ci/run` does that beside its build, since it is mostly waiting on the network); TISIM_BIN
# runs that tisim command instead of building one (`.ci/run` gives the test build's, since a
# build would wait for the tests that run beside this check to release the target folder).
set -euo pipefail
cd "$(dirname "$0")/.."
TASKS=${TASKS:-7}
MAX_ARRAY_SIZE=${MAX_ARRAY_SIZE:-3}
CONFIG=${CONFIG:-experiments/tests/fixtures/every-kind.toml}
NAME=$(sed -n 's/^name = "\(.*\)"$/\1/p' "$CONFIG" | head -1)
say() { echo "slurm-local: $*"; }
fail() { echo "slurm-local: FAILED: $*" >&2; exit 1; }

[ "$(id -u)" = 0 ] || fail "must run as root (it installs packages and starts the Slurm daemons)"

if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
    say "installing slurm-wlm and munge"
    apt-get update -qq || fail "apt-get update"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge > /dev/null ||
        fail "apt-get install slurm-wlm munge"
fi
[ "${INSTALL_ONLY:-0}" != 1 ] || exit 0
[ -n "$NAME" ] || fail "$CONFIG has no name = \"...\" line"

host=$(hostname -s)
# The node line as slurmd sees this machine: declaring more CPUs or memory drains the node.
node=$(slurmd -C | head -1)
[[ $node == NodeName=* ]] || fail "slurmd -C printed no node line: $node"
conf=/etc/slurm/slurm.conf
marker="# written by tisim's scripts/slurm-local.sh"
if [ -e "$conf" ] && ! grep -qF "$marker" "$conf"; then
    fail "$conf exists and was not written by this script: not overwriting a real cluster's config"
fi
mkdir -p /etc/slurm /run/munge /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat > "$conf" << EOF
$marker
ClusterName=tisim-local
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
ReturnToService=2
MaxArraySize=$MAX_ARRAY_SIZE
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
$node State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

chown munge:munge /run/munge
if [ ! -s /etc/munge/munge.key ]; then
    mungekey --create > /dev/null
    chown munge: /etc/munge/munge.key
fi
pgrep -x munged > /dev/null || runuser -u munge -- /usr/sbin/munged || fail "munged did not start"
munge -n | unmunge > /dev/null || fail "munge cannot encode and decode a credential"
# Restarted, so that they read this config (a MaxArraySize of an earlier run would stay).
for daemon in slurmctld slurmd; do
    pkill -x "$daemon" && sleep 1 || true
done
slurmctld || fail "slurmctld did not start (see /var/log/slurm/slurmctld.log)"
slurmd || fail "slurmd did not start (see /var/log/slurm/slurmd.log)"
for _ in $(seq 60); do
    state=$(sinfo -h -o %t 2> /dev/null || true)
    [[ $state == idle* ]] && break
    sleep 1
done
[[ $state == idle* ]] || fail "the node is not idle after 60 s (state: '$state'; see /var/log/slurm/)"
say "Slurm is up: $(scontrol show config | grep -E '^MaxArraySize')"

if [ -n "${TISIM_BIN:-}" ]; then
    tisim=$TISIM_BIN
    [ -x "$tisim" ] || fail "TISIM_BIN=$tisim is not an executable"
else
    cargo build --release --locked -p tisim -q || fail "cargo build"
    tisim=$PWD/target/release/tisim
fi
work=$(mktemp -d /tmp/tisim-slurm-local.XXXXXX)
cleanup() {
    if [ "${KEEP:-0}" != 1 ]; then
        rm -rf "$work"
        pkill -x slurmd || true
        pkill -x slurmctld || true
    fi
}
trap cleanup EXIT

started=$SECONDS
"$tisim" run "$CONFIG" --results "$work/local" -q > /dev/null || fail "the local run"
local_seconds=$((SECONDS - started))
say "local run: $local_seconds s"

started=$SECONDS
submitted=$("$tisim" slurm "$CONFIG" --tasks "$TASKS" --results "$work/slurm" \
    --cpus-per-task 1 --mem 2G --time 00:30:00 --submit) || fail "tisim slurm --submit"
echo "$submitted"
merge=$(sed -n 's/^merge: job \([0-9]*\)$/\1/p' <<< "$submitted")
[ -n "$merge" ] || fail "no merge job id in tisim slurm's output"
grep -q '^pairs: job [0-9]*, ' <<< "$submitted" ||
    fail "$TASKS tasks with MaxArraySize $MAX_ARRAY_SIZE should need several arrays a stage"
deadline=$((SECONDS + 1800))
while squeue -h -j "$merge" 2> /dev/null | grep -q .; do
    [ $SECONDS -lt $deadline ] || fail "the merge job $merge has not finished after 30 minutes: $(squeue -h)"
    sleep 2
done
slurm_seconds=$((SECONDS - started))
logs=$work/slurm/$NAME/slurm/logs
merge_log=$(ls "$logs"/merge_*.out 2> /dev/null | head -1)
[ -n "$merge_log" ] || fail "the merge job left no log in $logs"
if [ ! -f "$work/slurm/$NAME/manifest.json" ]; then
    tail -n 20 "$logs"/*.out >&2
    fail "the merge wrote no results (its log: $merge_log)"
fi
diff -r "$work/local/$NAME/distances" "$work/slurm/$NAME/distances" ||
    fail "the sharded run's distances differ from the local run's"
say "$TASKS shards under Slurm (wall time from submission to merge: $slurm_seconds s, local run $local_seconds s): every file under distances/ is byte-identical to the local run's"
