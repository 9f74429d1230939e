#!/usr/bin/env bash
# Installs every Debian package dfc builds and runs with. Idempotent: packages already present are
# skipped without touching the network; quiet unless something fails, and then it says what and why.
#
# Why each package (one line each, so a reader can drop what a deployment does not need):
#   build-essential cmake pkg-config   compiler, CMake >= 3.25, pkg-config
#   libeigen3-dev                      Eigen 3.4: small dense linear algebra, the double-precision reference
#   cyclonedds-dev cyclonedds-tools Cyclone DDS C API, idlc (IDL compiler), ddsperf / ddsls for users
#   libmujoco-dev libqhull-dev         MuJoCo 2.2.2 headers and library (actor environments); its
#                                      CMake config names qhull's include dir, which it does not pull in
#   protobuf-compiler libprotobuf-dev  configs and checkpoints (.proto, text format)
#   libgtest-dev libgmock-dev          GoogleTest
#   libbenchmark-dev                   Google Benchmark (tests/bench)
#   libhdf5-dev                        D4RL / Minari HDF5 datasets (C and C++ APIs)
#   zlib1g-dev libzip-dev              OGBench .npz (zip + deflate)
#   libssl-dev openssl                 DDS Security: libcrypto checks a run's certificates and signed
#                                      documents; the openssl CLI makes them (`dfc security init`)
#   libcairo2-dev                      cairo: the figures (PNG, SVG, PDF) of `dfc plot` / `dfc report`
#   fonts-dejavu-core                  DejaVu Sans, the figures' font (fixed, so figures look the same
#                                      on every machine)
#   libcli11-dev                       CLI11: header-only subcommand parser for the dfc front end
#   nlohmann-json3-dev                 JSON output (--json) and Minari metadata.json
#   python3-numpy python3-h5py         tests only: files written by the reference writers (numpy's
#                                      savez_compressed as OGBench, h5py as D4RL / Minari) and read back
#   python3-torch                      tests only: the independent PyTorch reference of one gradient
#                                      step of every agent (tests/reference/)
#   python3-protobuf                   tests only: that reference reads each case's RunConfig text
#                                      with protobuf's parser (tests/reference/)
#   clang                              tests only: clang's -Wthread-safety analysis of the lock
#                                      annotations (tests/common/thread_safety_check.sh); g++ builds
#   iproute2                           tests only: `ip netns` / veth for the multi-host test (slim
#                                      Debian images lack it; the test skips without it)
#   ccache                             build only: the extra-column check's second build directory
#                                      reuses the main build's objects (tests/common/extra_column_check.sh)
#   qemu-user                          tests only: qemu-x86_64 runs dfc on emulated Haswell (AVX2
#                                      only) and qemu64 (no AVX) CPUs (tests/deploy/qemu_kernels_test.sh)
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev
  cyclonedds-dev cyclonedds-tools
  libmujoco-dev libqhull-dev
  protobuf-compiler libprotobuf-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libhdf5-dev
  zlib1g-dev libzip-dev
  libssl-dev openssl
  libcairo2-dev fonts-dejavu-core
  libcli11-dev
  nlohmann-json3-dev
  python3-numpy python3-h5py
  python3-torch
  python3-protobuf
  clang
  iproute2
  qemu-user
  ccache
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
  fi
fi

log=$(mktemp -t dfc-install-deps.XXXXXX.log)
export DEBIAN_FRONTEND=noninteractive
if ! $SUDO apt-get update -qq >"$log" 2>&1; then
  echo "install-deps: 'apt-get update' failed; is a Debian mirror reachable? Log: $log" >&2
  tail -n 20 "$log" >&2; exit 1
fi
if ! $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >>"$log" 2>&1; then
  echo "install-deps: 'apt-get install' failed for: ${missing[*]}" >&2
  echo "install-deps: these are Debian 12 (bookworm) package names; on another release check them with 'apt-cache policy NAME'. Log: $log" >&2
  tail -n 20 "$log" >&2; exit 1
fi
rm -f "$log"
