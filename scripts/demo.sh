#!/usr/bin/env bash
# The README's main command: installs dependencies, builds, and runs the main job on the embedded
# default. Today: the TT engine benchmark (lsp-bench tt). It grows into the full demo (train the quick
# skill library, start the daemon, plan the three paper domains) as those parts land.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
build=${LSP_BUILD_DIR:-build}
"$build/trainer/bench/lsp-bench" tt --threads 1
