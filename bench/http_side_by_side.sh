#!/usr/bin/env bash
# Several `swayid` server builds measured one after the other in the same
# minutes, for a before/after comparison: per build and round, a fresh
# server on a fresh SQLite file runs `http_latency` (the 2-minute 1 kHz
# workflow: JSON and binary uploads, fits with 1 and 12 starts, GET fit,
# memory and database growth), then a fresh one takes `bench_http`'s
# POST + fit load with the 2-minute 100 Hz recording (8 s each with 1 and 4
# clients). Build an older commit's server in a worktree and pass its
# binary:
#
#   bench/http_side_by_side.sh [--rounds N] NAME=BINARY...
#
# e.g. `bench/http_side_by_side.sh before=/tmp/swayid-b4505b9
# now=target/release/swayid`. Not a test: it measures; the clients are this
# tree's. The 100 Hz recording is `swayid simulate --mass 75 --height 1.8
# --noise-torque 3 --noise-sensor 0.03 --seed 1 --format json`.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=1
if [[ "${1:-}" == "--rounds" ]]; then
    rounds="$2"
    shift 2
fi
[[ $# -gt 0 ]] || { echo "usage: $0 [--rounds N] NAME=BINARY..." >&2; exit 2; }

cargo build --release --quiet -p swayid --bin swayid -p swayid-bench --bin http_latency --bin bench_http
target_dir="${CARGO_TARGET_DIR:-target}"
workdir="$(mktemp -d)"
server_pid=""
cleanup() {
    if [[ -n "$server_pid" ]]; then kill -TERM "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; fi
    rm -rf "$workdir"
}
trap cleanup EXIT

"$target_dir/release/swayid" simulate --mass 75 --height 1.8 --noise-torque 3 \
    --noise-sensor 0.03 --seed 1 --format json > "$workdir/rec100.json"

source bench/start_server.sh

# Starts BINARY on a fresh database; sets server_pid and addr.
start() {
    rm -f "$workdir"/bench.db*
    start_server "$1" "$workdir/serve" --db "$workdir/bench.db"
    server_pid=$started_pid
    addr=$started_addr
}

stop() {
    kill -TERM "$server_pid"
    wait "$server_pid" 2>/dev/null || true
    server_pid=""
}

for round in $(seq "$rounds"); do
    for named in "$@"; do
        name="${named%%=*}"
        binary="${named#*=}"
        echo "== $name, round $round, $(date -u +%H:%M:%S) UTC, load $(cut -d' ' -f1-3 /proc/loadavg)"
        start "$binary"
        "$target_dir/release/http_latency" --addr "$addr" --iterations 30 --warmup 3 \
            --pid "$server_pid" --db "$workdir/bench.db"
        stop
        start "$binary"
        "$target_dir/release/bench_http" "http://$addr" "$workdir/rec100.json" 8 1 4
        echo
        stop
    done
done
