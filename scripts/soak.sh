#!/usr/bin/env bash
# Soak test (not in CI): builds slithers-server and slithers-load if needed, starts the server on
# loopback (memory-only model repository), streams Plan calls from N clients for the given time
# and prints the load figures (steps/s, per-step latency p50/p90/p99/max, calls by status, the
# server's peak RSS and its growth after warm-up). Exit code: slithers-load's (0 = no failed call
# and RSS growth within the limit).
#
#   scripts/soak.sh [--duration SECONDS] [--clients N] [--build-dir DIR] [--warmup SECONDS]
#                   [--max-rss-growth-percent P] [--json FILE] [-- MORE-SLITHERS-LOAD-OPTIONS]
# Defaults: 1 h, 64 clients, build/soak (RelWithDebInfo), warm-up 60 s, growth limit 20 %.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
duration=3600 clients=64 build_dir="$root/build/soak" warmup="" growth=20 json=""
usage() { sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --duration) duration="$2"; shift 2 ;;
    --clients) clients="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --warmup) warmup="$2"; shift 2 ;;
    --max-rss-growth-percent) growth="$2"; shift 2 ;;
    --json) json="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    --) shift; break ;;
    *) echo "soak.sh: unknown option '$1'" >&2; usage >&2; exit 64 ;;
  esac
done
[[ "$duration" =~ ^[0-9]+$ && "$duration" -gt 0 ]] || { echo "soak.sh: --duration: expected whole seconds > 0, got '$duration'" >&2; exit 64; }
[[ "$clients" =~ ^[0-9]+$ && "$clients" -gt 0 ]] || { echo "soak.sh: --clients: expected an integer > 0, got '$clients'" >&2; exit 64; }
if [[ -z "$warmup" ]]; then
  warmup=$(( duration / 4 < 60 ? duration / 4 : 60 ))
fi

server_bin="$build_dir/server/slithers-server"
load_bin="$build_dir/tests/load/slithers-load"
if [[ ! -x "$server_bin" || ! -x "$load_bin" ]]; then
  echo "soak.sh: building slithers-server and slithers-load in $build_dir"
  if [[ ! -f "$build_dir/build.ninja" && ! -f "$build_dir/Makefile" ]]; then
    generator=()
    command -v ninja >/dev/null && generator=(-G Ninja)
    cmake -S "$root" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo
  fi
  cmake --build "$build_dir" -j "${SLITHERS_JOBS:-2}" --target slithers-server slithers-load
fi

json_args=()
[[ -n "$json" ]] && json_args=(--json "$json")
echo "soak.sh: $clients clients for $duration s (warm-up $warmup s) on $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
exec bash "$root/tests/load/run_load.sh" --server "$server_bin" --load "$load_bin" \
  --max-concurrent-plans "$clients" -- \
  --clients "$clients" --duration "$duration" --warmup "$warmup" \
  --max-rss-growth-percent "$growth" --progress 60 "${json_args[@]}" "$@"
