#!/usr/bin/env bash
# End-to-end HTTP latency of the lab workflow against a release `swayid serve`:
# POST a 2-minute 1 kHz recording as JSON (2 × 120 000 samples), POST a fit of
# it, GET the fit; then the same recording as raw float64 rows and fits with 1
# and 12 starts; prints p50/p99 per step, the server's peak memory around the
# first binary upload and the database's growth per recording.
# SWAYID_BIN selects another server binary (e.g. a build of an older commit).
#
#   bench/http_latency.sh [ITERATIONS]      (default 50)
#
# Not a test: it measures. The server runs on a free loopback port with a
# fresh SQLite file in a temporary directory, and is stopped at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
iterations="${1:-50}"

cargo build --release --quiet -p swayid --bin swayid -p swayid-bench --bin http_latency
target_dir="${CARGO_TARGET_DIR:-target}"
workdir="$(mktemp -d)"
server_pid=""
cleanup() {
    if [[ -n "$server_pid" ]]; then kill -TERM "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; fi
    if [[ -n "${KEEP_LOG:-}" ]]; then cp "$workdir/serve.err" "$KEEP_LOG"; fi
    rm -rf "$workdir"
}
trap cleanup EXIT

source bench/start_server.sh
start_server "${SWAYID_BIN:-$target_dir/release/swayid}" "$workdir/serve" --db "$workdir/bench.db"
server_pid=$started_pid
addr=$started_addr

"$target_dir/release/http_latency" --addr "$addr" --iterations "$iterations" \
    --pid "$server_pid" --db "$workdir/bench.db"
