#!/usr/bin/env bash
# CI: the Python package (python/): build it with maturin into a fresh venv,
# run its pytest suite against the swayid binary cargo already built
# (target/debug/swayid, no second build profile of the root crate) and run
# the example script.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

export CI=true
venv="$root/target/python-venv"
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install --quiet "maturin>=1.9,<2" numpy pytest pandas mypy

cargo build -p swayid --bin swayid
export SWAYID_BIN="$root/target/debug/swayid"

# A debug build shares target/ with the workspace build (same profile, so
# most dependencies are already compiled) and gives the same numbers bit
# for bit: the tests compare against the debug CLI.
(cd python && VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" CARGO_TARGET_DIR="$root/target" \
    "$venv/bin/maturin" develop --quiet)

# The bindings are lint-clean too (their own workspace: the root clippy
# run does not see them).
(cd python && PATH="$venv/bin:$PATH" CARGO_TARGET_DIR="$root/target" \
    cargo clippy --all-targets -- -D warnings)

# pytest exits 5 when it collected no tests: that is a failure here too.
status=0
(cd python && "$venv/bin/python" -m pytest -q tests) || status=$?
if [ "$status" -ne 0 ]; then
    echo "python.sh: pytest failed (exit $status; 5 means no tests were collected)" >&2
    exit 1
fi

# The stubs and annotations type-check (editors and users read them).
(cd "$root/target" && "$venv/bin/python" -m mypy -p swayid --ignore-missing-imports)

"$venv/bin/python" examples/python/identify.py
