#!/usr/bin/env bash
# Configures and builds LSP (Release) into ${LSP_BUILD_DIR:-build}. Extra args go to cmake configure.
# LSP_TARGETS="a b" builds only those targets (and what they need); default: everything.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${LSP_BUILD_DIR:-build}
mkdir -p "$build"
echo "build: configuring $build (log: $build/configure.log)"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
targets=()
for t in ${LSP_TARGETS:-}; do targets+=(--target "$t"); done
echo "build: compiling ${LSP_TARGETS:-everything} with $(nproc) jobs ([ n%] is the share of the build done)"
SECONDS=0
cmake --build "$build" -j"$(nproc)" "${targets[@]}"
echo "build: done in $SECONDS s"
