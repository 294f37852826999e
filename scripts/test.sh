#!/usr/bin/env bash
# Every test: installs what it needs (apt), builds with warnings as errors and runs the whole
# suite, then the load test (64 clients for 2 min) on its own, then the core suite again under
# ASan + UBSan, then the integration, client, security and fault tests (server and client) under
# ThreadSanitizer, then each libFuzzer target for a bounded time, then the container end-to-end
# check. Works as root on a fresh Debian 12 machine. .ci/run calls exactly this.
#   SLITHERS_SKIP_LOAD=1, SLITHERS_SKIP_SANITIZE=1, SLITHERS_SKIP_TSAN=1, SLITHERS_SKIP_FUZZ=1,
#   SLITHERS_SKIP_IMAGE_E2E=1 skip those stages; SLITHERS_FUZZ_SECONDS (default 60) is the time per
#   fuzz target.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
scripts/install-deps.sh build test browser

# core/ must stay free of the network stack.
if grep -rInE '#include\s*[<"](grpc|google/protobuf)' core/; then
  echo "core/ includes gRPC or Protobuf" >&2
  exit 1
fi

# The repository is self-contained: nothing may refer to a path outside the checkout.
scripts/check-self-contained.sh

cmake --preset ci -G Ninja
cmake --build --preset ci -j"$(nproc)"
# The load test gets the machine to itself (it would slow the others and be slowed by them).
ctest --preset ci -j"$(nproc)" --timeout 900 --label-exclude load
echo "stage tests: $(( $(date +%s) - start )) s"

if [ "${SLITHERS_SKIP_LOAD:-0}" != 1 ]; then
  ctest --preset ci --timeout 900 --label-regex load --verbose
  echo "stage load: $(( $(date +%s) - start )) s"
fi

if [ "${SLITHERS_SKIP_SANITIZE:-0}" != 1 ]; then
  cmake --preset asan -G Ninja -DSLITHERS_BUILD_SERVICE=OFF
  cmake --build --preset asan -j"$(nproc)"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --preset asan -j"$(nproc)" --timeout 900
  echo "stage sanitizers: $(( $(date +%s) - start )) s"
fi

if [ "${SLITHERS_SKIP_TSAN:-0}" != 1 ]; then
  # The preset builds only the service's test binaries and what they run, and selects their tests
  # (labels integration, client, security, fault; not the Python ones, nor the two that bound the
  # server's RSS, which TSan's shadow memory multiplies).
  cmake --preset tsan -G Ninja
  cmake --build --preset tsan -j"$(nproc)"
  # Every process also writes its reports to a file: a report in a subprocess that the test does
  # not check (a slithers-server it kills, the CLI) fails the stage too.
  tsan_reports="$PWD/build/tsan/tsan-reports"
  rm -rf "$tsan_reports" && mkdir -p "$tsan_reports"
  tsan_failed=0
  TSAN_OPTIONS="log_path=$tsan_reports/report" ctest --preset tsan -j"$(nproc)" --timeout 900 || tsan_failed=1
  if compgen -G "$tsan_reports/report.*" >/dev/null; then
    cat "$tsan_reports"/report.* >&2
    echo "ThreadSanitizer reports above (files in $tsan_reports)" >&2
    tsan_failed=1
  fi
  [ "$tsan_failed" = 0 ] || exit 1
  echo "stage tsan: $(( $(date +%s) - start )) s"
fi

if [ "${SLITHERS_SKIP_FUZZ:-0}" != 1 ]; then
  scripts/install-deps.sh fuzz
  scripts/fuzz.sh "${SLITHERS_FUZZ_SECONDS:-60}"
  echo "stage fuzz: $(( $(date +%s) - start )) s"
fi

if [ "${SLITHERS_SKIP_IMAGE_E2E:-0}" != 1 ] && [ -x deploy/image-e2e.sh ]; then
  scripts/install-deps.sh container
  deploy/image-e2e.sh
  echo "stage image e2e: $(( $(date +%s) - start )) s"
fi
