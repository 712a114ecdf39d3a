#!/usr/bin/env bash
# CI: schemathesis against openapi.yaml. Installs schemathesis from PyPI into
# its own venv, starts `swayid serve` on a free port with a fresh database,
# runs for a bounded time (SCHEMATHESIS_SECONDS, default 150) and fails on any
# server error or response that violates the schema.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${SCHEMATHESIS_SECONDS:-150}"
venv="target/schemathesis-venv"
if [ ! -x "$venv/bin/schemathesis" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet 'schemathesis>=4.32,<5'
fi

cargo build --quiet -p swayid --bin swayid
work="$(mktemp -d)"
port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
target/debug/swayid serve --addr "127.0.0.1:$port" --db "$work/swayid.db" >"$work/server.log" 2>&1 &
server=$!
cleanup() {
    kill "$server" 2>/dev/null || true
    wait "$server" 2>/dev/null || true
    rm -rf "$work"
}
trap cleanup EXIT
for _ in $(seq 1 100); do
    if python3 -c "import urllib.request, sys; urllib.request.urlopen(sys.argv[1], timeout=1)" "http://127.0.0.1:$port/healthz" 2>/dev/null; then break; fi
    sleep 0.1
done

status=0
# One worker: with two, hypothesis's strategy descriptions parse source with
# `ast` in two threads at once, which CPython 3.11.7 (this machine's) cannot
# do (gh-106905, fixed in 3.11.8: "AST constructor recursion depth mismatch",
# a schemathesis runtime error, not a finding about the API).
"$venv/bin/schemathesis" run openapi.yaml \
    --url "http://127.0.0.1:$port" \
    --checks not_a_server_error,response_schema_conformance,status_code_conformance,content_type_conformance \
    --max-time "$seconds" \
    --request-timeout 60 \
    --workers 1 \
    --seed 1 \
    --suppress-health-check all \
    --no-color || status=$?
if ! kill -0 "$server" 2>/dev/null; then
    echo "schemathesis: the server died; its log:" >&2
    tail -n 50 "$work/server.log" >&2
    status=1
fi
exit "$status"
