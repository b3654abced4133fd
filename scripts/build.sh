#!/usr/bin/env bash
# Configures and builds LSP (Release) into ${LSP_BUILD_DIR:-build}. Extra args go to cmake configure.
# LSP_TARGETS="a b" builds only those targets (and what they need); default: everything.
# A new build folder uses Ninja when it is installed (one dependency graph for all targets, so both
# cores stay busy) and unity translation units (LSP_UNITY_BUILD; LSP_UNITY=0 turns them off): the
# cost of a cold build is the headers every file parses, and a library compiled as a few large
# units parses them a few times (docs/decisions/first-run.md).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${LSP_BUILD_DIR:-build}
mkdir -p "$build"
generator=()
if [[ ! -f "$build/CMakeCache.txt" ]] && command -v ninja > /dev/null; then generator=(-G Ninja); fi
unity=ON
[[ "${LSP_UNITY:-1}" == "0" ]] && unity=OFF
echo "build: configuring $build (log: $build/configure.log)"
cmake -S . -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DLSP_UNITY_BUILD=$unity "$@" > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
targets=()
for t in ${LSP_TARGETS:-}; do targets+=(--target "$t"); done
progress="[n/total] steps done"
grep -q "^CMAKE_GENERATOR:INTERNAL=Unix Makefiles" "$build/CMakeCache.txt" && progress="[ n%] is the share of a target done"
echo "build: compiling ${LSP_TARGETS:-everything} with $(nproc) jobs ($progress)"
SECONDS=0
cmake --build "$build" -j"$(nproc)" "${targets[@]}"
echo "build: done in $SECONDS s"
