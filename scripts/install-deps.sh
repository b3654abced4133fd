#!/usr/bin/env bash
# Installs the Debian packages LSP builds with. Idempotent: does nothing when all are present.
# Usage: scripts/install-deps.sh [--without-torch]
#   libtorch (the SAC/PPO baselines of lsp-bench skills) is installed by default; without it
#   everything else still builds and the baselines are reported as not built.
set -euo pipefail
# libmujoco-dev: plan execution in physics; libsystemd-dev: socket activation and readiness of the
# daemon; libopenmpi-dev: batch benchmarks across machines; python3-pytest: the Python client's tests.
pkgs=(g++ cmake make libeigen3-dev libhdf5-dev libcli11-dev libspdlog-dev catch2 nlohmann-json3-dev libomp-dev
      libmujoco-dev libsystemd-dev libopenmpi-dev openmpi-bin python3 python3-pytest)
if [[ "${1:-}" != "--without-torch" && "${LSP_WITH_TORCH:-1}" != "0" ]]; then pkgs+=(libtorch-dev); fi
missing=()
for p in "${pkgs[@]}"; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p"); done
if ((${#missing[@]} == 0)); then echo "install-deps: all ${#pkgs[@]} packages present"; exit 0; fi
echo "install-deps: installing ${missing[*]}"
SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" > /tmp/lsp-install-deps.log 2>&1 \
  || { tail -30 /tmp/lsp-install-deps.log; exit 1; }
echo "install-deps: done"
