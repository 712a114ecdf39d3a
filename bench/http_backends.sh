#!/usr/bin/env bash
# POST recording + fit round trips per second against a release `swayid
# serve` on each store: SQLite (one instance, fresh file), PostgreSQL (one
# instance, fresh schema), and PostgreSQL with two instances on that schema
# sharing the clients. Load from bench/src/bin/bench_http.rs.
#
#   bench/http_backends.sh [SECONDS] [CLIENTS]      (default 8 s, 4 clients)
#
# Not a test: it measures. PostgreSQL is $SWAYID_TEST_POSTGRES (default the
# machine's postgres://postgres@127.0.0.1:5432/test, see .ci/postgres.sh); the
# schema is dropped at the end. The recording is `swayid simulate`'s 2-minute
# 100 Hz one (6 cycles of prts-80, seed 1), as in bench/compare.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-8}"
clients="${2:-4}"
pg="${SWAYID_TEST_POSTGRES:-postgres://postgres@127.0.0.1:5432/test}"

cargo build --release --quiet -p swayid --bin swayid -p swayid-bench --bin bench_http
target_dir="${CARGO_TARGET_DIR:-target}"
swayid="$target_dir/release/swayid"
workdir="$(mktemp -d)"
schema="swayid_bench_$$"
pids=()
cleanup() {
    for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done
    psql "$pg" -qc "DROP SCHEMA IF EXISTS $schema CASCADE" >/dev/null 2>&1 || true
    rm -rf "$workdir"
}
trap cleanup EXIT

"$swayid" simulate --preset prts-80 --cycles 6 --sample-rate 100 --m 75 --h 0.83 --J 66 \
    --noise-torque 1.0 --seed 1 --format json > "$workdir/rec.json"

source bench/start_server.sh

# Starts `swayid serve` with the given --db flags; sets `url` to its base URL.
serve() {
    start_server "$swayid" "$workdir/serve${#pids[@]}" "$@"
    pids+=("$started_pid")
    url="http://$started_addr"
}

stop_all() {
    for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done
    pids=()
}

run() {
    local name=$1 urls=$2
    "$target_dir/release/bench_http" "$urls" "$workdir/rec.json" "$seconds" "$clients" \
        | python3 -c '
import json, sys
lv = json.load(sys.stdin)["levels"][0]
ms = lambda k: "%.2f / %.2f ms" % (lv[k]["p50_ms"], lv[k]["p99_ms"])
print("| %s | %d | %.1f | %s | %s | %s | %d |" % (sys.argv[1], lv["clients"], lv["operations_per_s"],
      ms("operation"), ms("post_recording"), ms("post_fit"), lv["errors"]))
' "$name"
}

echo "recording: $(wc -c < "$workdir/rec.json") bytes of JSON; $seconds s per row; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| store | clients | operations/s | operation p50 / p99 | POST recording p50 / p99 | POST fit p50 / p99 | errors |"
echo "|---|---|---|---|---|---|---|"
serve --db "$workdir/bench.db"
run "SQLite, 1 instance" "$url"
stop_all
serve --db "$pg" --db-schema "$schema"
run "PostgreSQL, 1 instance" "$url"
stop_all
serve --db "$pg" --db-schema "$schema"
first="$url"
serve --db "$pg" --db-schema "$schema"
run "PostgreSQL, 2 instances" "$first,$url"
stop_all
echo
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
