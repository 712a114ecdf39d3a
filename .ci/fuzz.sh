#!/usr/bin/env bash
# CI: fuzz the recording and config parsers for a bounded time on the stable
# toolchain (no sanitizer: `-s none`), then fail if any target crashed.
# Crashes land in fuzz/artifacts/<target>/; copy them to
# fuzz/regressions/<target>/ so core/tests/fuzz_replay.rs replays them.
# FUZZ_SECONDS per target (default 30; 8 targets stay under 4.5 minutes).
# A fixed seed makes the run reproducible: the same mutations in the same
# order as when it was last run by hand.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${FUZZ_SECONDS:-30}"
if ! command -v cargo-fuzz >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked --version '^0.13'
fi

# The committed seeds stay as they are: the fuzzer grows a scratch copy.
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for target in csv_recording json_recording study_config mat_recording c3d_recording frf_points npy_recording f64le_recording; do
    mkdir -p "$work/$target"
    cp fuzz/corpus/"$target"/* "$work/$target/"
    echo "fuzz: $target for ${seconds}s"
    (cd fuzz && cargo fuzz run -s none "$target" "$work/$target" -- \
        -max_total_time="$seconds" -seed=1 -max_len=65536 -rss_limit_mb=2048 -print_final_stats=1) \
        2>&1 | tail -n 25
done
