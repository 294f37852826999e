#!/usr/bin/env bash
# Fuzzing (tests/fuzz/README.md): builds the preset fuzz (clang, libFuzzer, ASan + UBSan, asserts
# on), runs every target for a bounded time on a fresh copy of its seeds, then replays every
# committed crash input of tests/fuzz/regressions/<target>/.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET]     (default 60; CI: 60; urdf runs 4 times as long)
#   SLITHERS_FUZZ_TARGETS="urdf requests" scripts/fuzz.sh 30    (a subset)
#
# A target with a dictionary tests/fuzz/<target>.dict gets it (-dict=). urdf, whose input nests and
# crashed the server once (issue 15), runs ${SLITHERS_FUZZ_URDF_FACTOR:-4} x SECONDS_PER_TARGET.
#
# Installs nothing: needs clang and libclang-rt-14-dev (scripts/install-deps.sh fuzz). Writes only
# under build/fuzz/ (run/<target>/: corpus, log, crash files). Exits non-zero when a target crashes,
# hits UB, an assertion or a fuzz check, hangs (> 10 s on one input), uses more than 2 GB or leaks,
# naming the target and the input that did it (copy it to tests/fuzz/regressions/<target>/ once
# fixed).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

secs=${1:-60}
if ! [[ "$secs" =~ ^[0-9]+$ ]] || [ "$secs" -lt 1 ]; then
  echo "fuzz.sh: SECONDS_PER_TARGET must be a positive integer, got '$secs'" >&2
  exit 2
fi
targets=(${SLITHERS_FUZZ_TARGETS:-path_csv trajectory_csv urdf model_json requests})

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz.sh: clang++ not found: install the fuzz group first (scripts/install-deps.sh fuzz)" >&2
  exit 2
fi
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' > "$probe/p.cpp"
if ! clang++ -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" 2> "$probe/err"; then
  echo "fuzz.sh: clang++ cannot link a libFuzzer target (libclang-rt-14-dev missing? scripts/install-deps.sh fuzz):" >&2
  cat "$probe/err" >&2
  exit 2
fi

start=$(date +%s)
cmake --preset fuzz -G Ninja > /dev/null
cmake --build --preset fuzz -j2
echo "fuzz.sh: build $(( $(date +%s) - start )) s"

build=$root/build/fuzz
bin_dir=$build/tests/fuzz
run=$build/run
# halt_on_error: the first error ends the run; UBSan is built with -fno-sanitize-recover=all.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1

failed=()
summary=()
for t in "${targets[@]}"; do
  bin=$bin_dir/slithers_fuzz_$t
  if [ ! -x "$bin" ]; then
    echo "fuzz.sh: no fuzz target '$t' ($bin not built)" >&2
    failed+=("$t (not built)")
    continue
  fi
  dir=$run/$t
  rm -rf "$dir"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  # Inputs are capped at 128 kB (the large regression inputs are replayed whole below).
  # Seeds: committed ones, the generated ones (make_seeds: built-in models, generators, the
  # shared URDF files) and the regressions.
  for src in "$root/tests/fuzz/seeds/$t" "$bin_dir/seeds/$t" "$root/tests/fuzz/regressions/$t"; do
    [ -d "$src" ] && cp -r "$src/." "$dir/corpus/"
  done
  t_secs=$secs
  [ "$t" = urdf ] && t_secs=$(( secs * ${SLITHERS_FUZZ_URDF_FACTOR:-4} ))
  dict=()
  [ -f "$root/tests/fuzz/$t.dict" ] && dict=(-dict="$root/tests/fuzz/$t.dict")
  echo "fuzz.sh: $t for ${t_secs} s on $(ls "$dir/corpus" | wc -l) seeds${dict:+, dictionary $t.dict}"
  rc=0
  "$bin" -max_total_time="$t_secs" -max_len=131072 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    "${dict[@]}" -artifact_prefix="$dir/artifacts/" "$dir/corpus" > "$dir/log" 2>&1 || rc=$?
  done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$dir/log" | tail -1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$dir/log" | tail -1)
  peak=$(sed -n 's/^stat::peak_rss_mb: *//p' "$dir/log" | tail -1)
  cov=$(echo "$done_line" | sed -n 's/.*cov: \([0-9]*\).*/\1/p')
  ft=$(echo "$done_line" | sed -n 's/.*ft: \([0-9]*\).*/\1/p')
  corp=$(echo "$done_line" | sed -n 's/.*corp: \([0-9]*\).*/\1/p')
  summary+=("$(printf '%-15s runs %-9s exec/s %-7s cov %-6s ft %-6s corpus %-5s peak_rss_mb %s' \
    "$t" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "${peak:-?}")")
  artifact=$(ls -1 "$dir/artifacts" 2>/dev/null | head -1)
  if [ "$rc" -ne 0 ] || [ -n "$artifact" ]; then
    echo "fuzz.sh: FAILED: target $t (exit $rc), input: ${artifact:+$dir/artifacts/$artifact}, log: $dir/log" >&2
    # The finding itself, not Protobuf's parse warnings (logged for every invalid UTF-8 string).
    grep -v '^\[libprotobuf ' "$dir/log" |
      grep -E 'ERROR|SUMMARY|fuzz check|assertion|runtime error|deadly signal|[Tt]imeout|out-of-memory|leak' |
      head -10 >&2 || true
    failed+=("$t: ${artifact:+$dir/artifacts/$artifact}")
  fi
done

# The regressions: every committed crash input, once each (libFuzzer runs files given as arguments).
for t in "${targets[@]}"; do
  bin=$bin_dir/slithers_fuzz_$t
  reg=$root/tests/fuzz/regressions/$t
  [ -x "$bin" ] && [ -d "$reg" ] || continue
  mapfile -t files < <(find "$reg" -type f ! -name '.*' | sort)
  [ ${#files[@]} -gt 0 ] || continue
  rc=0
  "$bin" -timeout=10 -rss_limit_mb=2048 "${files[@]}" > "$run/$t.regressions.log" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "fuzz.sh: FAILED: regression of $t (exit $rc), log: $run/$t.regressions.log" >&2
    grep -E 'Running:|ERROR|SUMMARY|fuzz check' "$run/$t.regressions.log" | tail -5 >&2 || true
    failed+=("$t: regressions")
  else
    echo "fuzz.sh: $t: ${#files[@]} regression inputs pass"
  fi
done

echo "fuzz.sh: ${secs} s per target, total $(( $(date +%s) - start )) s"
printf '  %s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: ${#failed[@]} failed:" >&2
  printf '  %s\n' "${failed[@]}" >&2
  exit 1
fi
echo "fuzz.sh: ${#targets[@]} targets, no crash"
