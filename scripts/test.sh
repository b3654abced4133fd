#!/usr/bin/env bash
# The README's test command: installs dependencies, configures, builds and runs every test (ctest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DLSP_BUILD_TESTS=ON  # ON again after a demo build, which turns the tests off
ctest --test-dir "${LSP_BUILD_DIR:-build}" --output-on-failure -j2 --timeout 600
