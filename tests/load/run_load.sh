#!/usr/bin/env bash
# Runs slithers-load against a fresh slithers-server on loopback:
#   run_load.sh --server BIN --load BIN [--max-concurrent-plans N] [--log-dir DIR] -- LOAD-OPTIONS...
# The server listens on 127.0.0.1:0 with a memory-only model repository; its pid goes to the load
# tool (--server-pid) for the memory figures. After the load the server gets SIGTERM and must exit
# 0. Exit code: the load tool's, else 1 if the server failed to start or to stop cleanly.
# Used by the LoadTest ctest (tests/load/CMakeLists.txt) and scripts/soak.sh.
set -euo pipefail

server_bin="" load_bin="" max_plans=128 log_dir=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --server) server_bin="$2"; shift 2 ;;
    --load) load_bin="$2"; shift 2 ;;
    --max-concurrent-plans) max_plans="$2"; shift 2 ;;
    --log-dir) log_dir="$2"; shift 2 ;;
    --) shift; break ;;
    *) echo "run_load.sh: unknown option '$1' (options go after --)" >&2; exit 64 ;;
  esac
done
[[ -x "$server_bin" ]] || { echo "run_load.sh: --server: '$server_bin' is not an executable" >&2; exit 64; }
[[ -x "$load_bin" ]] || { echo "run_load.sh: --load: '$load_bin' is not an executable" >&2; exit 64; }

own_log_dir=0
if [[ -z "$log_dir" ]]; then
  log_dir="$(mktemp -d "${TMPDIR:-/tmp}/slithers-load-XXXXXX")"
  own_log_dir=1
fi
mkdir -p "$log_dir"
out="$log_dir/server.out" err="$log_dir/server.err"

"$server_bin" --listen 127.0.0.1:0 --log-level warn --max-concurrent-plans "$max_plans" \
  --grace-seconds 5 --replica-id load >"$out" 2>"$err" &
server_pid=$!
stop_server() {
  if kill -0 "$server_pid" 2>/dev/null; then kill -KILL "$server_pid" 2>/dev/null || true; fi
}
trap stop_server EXIT

port=""
for _ in $(seq 1 600); do
  if ! kill -0 "$server_pid" 2>/dev/null; then
    echo "run_load.sh: slithers-server exited at start:" >&2
    cat "$err" >&2
    exit 1
  fi
  port="$(sed -n 's/^listening on port \([0-9][0-9]*\)$/\1/p' "$out" | head -n1)"
  [[ -n "$port" ]] && break
  sleep 0.1
done
[[ -n "$port" ]] || { echo "run_load.sh: slithers-server did not report its port within 60 s" >&2; exit 1; }
echo "run_load.sh: slithers-server pid $server_pid on 127.0.0.1:$port (max-concurrent-plans $max_plans)"

set +e
"$load_bin" --target "127.0.0.1:$port" --server-pid "$server_pid" "$@"
load_rc=$?
kill -TERM "$server_pid"
wait "$server_pid"
server_rc=$?
set -e
trap - EXIT

if [[ $server_rc -ne 0 ]]; then
  echo "run_load.sh: slithers-server exited with $server_rc after SIGTERM; its stderr:" >&2
  tail -n 50 "$err" >&2
  [[ $load_rc -eq 0 ]] && load_rc=1
fi
if [[ $load_rc -ne 0 && -s "$err" ]]; then
  echo "run_load.sh: last lines of the server's log:" >&2
  tail -n 20 "$err" >&2
fi
[[ $own_log_dir -eq 1 ]] && rm -rf "$log_dir"
exit "$load_rc"
