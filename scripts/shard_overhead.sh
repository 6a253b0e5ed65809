#!/usr/bin/env bash
# What sharding costs: CONFIG run cold on this machine, then cold again as N shards one after
# the other (the describe stage of each, then the pairs of each) and merged. Prints each part's
# time, the shards' sum against the unsharded run, the merge's own time, and checks that the
# merged distances are byte-identical to the unsharded run's.
#
#   scripts/shard_overhead.sh CONFIG N [WORK]   (WORK: a scratch folder, default a new one in /tmp)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: $0 CONFIG N [WORK]" >&2; exit 2; }
config=$1
n=$2
work=${3:-$(mktemp -d /tmp/tisim-shard-overhead.XXXXXX)}
export TISIM_DATA_DIR="${TISIM_DATA_DIR:-$(cd .. && pwd)/shared/data}"
cargo build --release --locked -q -p tisim
tisim=$PWD/target/release/tisim
name=$(sed -n 's/^name *= *"\(.*\)"/\1/p' "$config" | head -1)
now() { date +%s.%N; }
timed() { # LABEL COMMAND...: runs it, prints and returns (in $elapsed) its wall time
    local start
    start=$(now)
    "${@:2}" > /dev/null
    elapsed=$(awk -v a="$start" -v b="$(now)" 'BEGIN { print b - a }')
    printf '%-28s %9.1f s\n' "$1" "$elapsed"
}

rm -rf "$work/whole" "$work/sharded"
timed "unsharded run" "$tisim" run "$config" --results "$work/whole" -q
whole=$elapsed
sum=0
for stage in describe pairs; do
    for k in $(seq "$n"); do
        extra=()
        [ "$stage" = describe ] && extra=(--describe-only)
        timed "shard $k/$n, $stage" "$tisim" run "$config" --results "$work/sharded" -q \
            --shard "$k/$n" "${extra[@]}"
        sum=$(awk -v a="$sum" -v b="$elapsed" 'BEGIN { print a + b }')
    done
done
timed "merge" "$tisim" merge "$config" --tasks "$n" --results "$work/sharded" -q
merge=$elapsed
diff -r "$work/whole/$name/distances" "$work/sharded/$name/distances" > /dev/null ||
    { echo "the merged distances differ from the unsharded run's" >&2; exit 1; }
awk -v s="$sum" -v w="$whole" -v m="$merge" 'BEGIN {
    printf "shards together: %.1f s against %.1f s unsharded (%+.1f%%); merge %.1f s; distances byte-identical\n", s, w, 100 * (s - w) / w, m
}'
