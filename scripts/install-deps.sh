#!/usr/bin/env bash
# Installs every Debian 12 package the project needs. Idempotent: skips apt entirely when all
# requested packages are already installed. Used by README, .ci/run and the Dockerfile.
#
#   scripts/install-deps.sh [build] [test] [runtime] [container] [browser] [fuzz]
#
# Default (no argument): build + test.
set -euo pipefail

build=(cmake g++ make ninja-build pkg-config git ca-certificates
       libeigen3-dev libnlopt-cxx-dev libspdlog-dev libfmt-dev
       libgrpc++-dev protobuf-compiler protobuf-compiler-grpc libprotobuf-dev
       liburdfdom-dev libcli11-dev libssl-dev)
test=(libgtest-dev libgmock-dev googletest libbenchmark-dev
      liborocos-kdl-dev libkdl-parser-dev yamllint openssl procps curl python3 python3-yaml
      docker-compose kubernetes-client)
runtime=(libnlopt-cxx0 libspdlog1.10 libfmt9 libgrpc++1.51 libgrpc29 libprotobuf32
         liburdfdom-model3.0 libssl3 ca-certificates)
container=(podman debootstrap buildah fuse-overlayfs uidmap)
browser=(chromium)
fuzz=(clang libclang-rt-14-dev)
# The Python client package (client/python) and its pytest tests (tests/python).
test+=(python3-grpcio python3-protobuf python3-numpy python3-pytest python3-matplotlib python3-venv
       python3-pip python3-setuptools python3-wheel)

want=()
[ $# -eq 0 ] && set -- build test
for group in "$@"; do
  case "$group" in
    build) want+=("${build[@]}") ;;
    test) want+=("${test[@]}") ;;
    runtime) want+=("${runtime[@]}") ;;
    container) want+=("${container[@]}") ;;
    browser) want+=("${browser[@]}") ;;
    fuzz) want+=("${fuzz[@]}") ;;
    *) echo "install-deps: unknown group '$group' (build|test|runtime|container|browser|fuzz)" >&2; exit 2 ;;
  esac
done

# Packages wanted only for a command they install: a machine that already has the command from
# another package (kubectl from Kubernetes' own repository, say) keeps it, since installing
# Debian's package over it would fail on the shared file.
declare -A for_command=([kubernetes-client]=kubectl [docker-compose]=docker-compose)

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" && continue
  cmd="${for_command[$p]:-}"
  if [ -n "$cmd" ] && command -v "$cmd" >/dev/null 2>&1; then
    echo "install-deps: $p skipped: $cmd is already installed ($(command -v "$cmd"))"
    continue
  fi
  missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
