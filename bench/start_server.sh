# Sourced by the bench scripts (not run on its own): starts a `swayid serve`
# on a free loopback port and waits for the address it prints.
#
#   start_server BINARY LOG_PREFIX [SERVE_FLAG...]
#
# runs `BINARY serve --addr 127.0.0.1:0 SERVE_FLAG...` in the background
# (RUST_LOG=warn unless set), its stdout in LOG_PREFIX.out and stderr in
# LOG_PREFIX.err; sets `started_pid` and `started_addr` (host:port). Exits
# the calling script, with the server's stderr, if no address was printed
# within 10 s.
start_server() {
    local binary=$1 log=$2
    shift 2
    RUST_LOG="${RUST_LOG:-warn}" "$binary" serve --addr 127.0.0.1:0 "$@" > "$log.out" 2> "$log.err" &
    started_pid=$!
    for _ in $(seq 200); do
        grep -q '^listening on ' "$log.out" 2>/dev/null && break
        sleep 0.05
    done
    started_addr="$(sed -n 's/^listening on //p' "$log.out")"
    [[ -n "$started_addr" ]] || { echo "$binary did not start:" >&2; cat "$log.err" >&2; exit 1; }
}
