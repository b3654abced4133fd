#!/usr/bin/env bash
# Installs the Debian packages LSP builds with. Idempotent: does nothing when all are present.
# Usage: scripts/install-deps.sh [--demo] [--without-torch]
#   (default)  everything: the tests, the RL baselines (libtorch), physics execution, socket
#              activation, batch runs, the Python client's tests
#   --demo     only what scripts/demo.sh builds: the compiler, CMake, Ninja and the libraries of lsp-train,
#              lsp-plannerd and lsp-plan
#   --without-torch  the full set without libtorch (the SAC/PPO baselines of lsp-bench skills are then
#              reported as not built); also LSP_WITH_TORCH=0
# Progress: one line per package downloaded and per package set up, counted against the total.
set -euo pipefail
# libmujoco-dev: plan execution in physics (lsp-plannerd's `execute`, which the demo runs).
demo=(g++ cmake make ninja-build libeigen3-dev libhdf5-dev libcli11-dev libspdlog-dev nlohmann-json3-dev libomp-dev libmujoco-dev)
# catch2: the tests; libsystemd-dev: socket activation and
# readiness of the daemon; libopenmpi-dev: batch benchmarks across machines; python3-pytest and
# python3-pip: the Python client's tests (pip: its offline install); libtorch-dev: the RL baselines.
full=("${demo[@]}" catch2 libsystemd-dev pkg-config libopenmpi-dev openmpi-bin python3 python3-pytest python3-pip)
set_name=full
torch=1
for a in "$@"; do
  case "$a" in
    --demo) set_name=demo ;;
    --without-torch) torch=0 ;;
    *) echo "install-deps: unknown argument '$a'; allowed: --demo, --without-torch" >&2; exit 2 ;;
  esac
done
[[ "${LSP_WITH_TORCH:-1}" == "0" ]] && torch=0
if [[ $set_name == demo ]]; then pkgs=("${demo[@]}"); else pkgs=("${full[@]}"); ((torch)) && pkgs+=(libtorch-dev); fi
missing=()
for p in "${pkgs[@]}"; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p"); done
if ((${#missing[@]} == 0)); then echo "install-deps: all ${#pkgs[@]} packages of the $set_name set present"; exit 0; fi
SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
log=/tmp/lsp-install-deps.log
echo "install-deps: $set_name set, installing ${missing[*]} (log: $log)"
echo "install-deps: apt-get update"
$SUDO apt-get update -qq > "$log" 2>&1 || { tail -30 "$log"; exit 1; }
total=$(apt-get install -s --no-install-recommends "${missing[@]}" 2>> "$log" | grep -c '^Inst ' || true)
echo "install-deps: $total packages with their dependencies"
# apt-get's own lines, counted: "Get:" per download, "Setting up" per package configured.
progress() {
  local got=0 set=0 line
  while IFS= read -r line; do
    printf '%s\n' "$line" >> "$log"
    case "$line" in
      Get:*) got=$((got + 1)); printf 'install-deps: downloaded %d/%d (%d s)\n' "$got" "$total" "$SECONDS" ;;
      "Setting up "*) set=$((set + 1)); read -r _ _ name _ <<< "$line"; printf 'install-deps: set up %d/%d %s (%d s)\n' "$set" "$total" "$name" "$SECONDS" ;;
    esac
  done
}
SECONDS=0
if ! DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}" 2>&1 | progress; then
  tail -30 "$log"
  exit 1
fi
echo "install-deps: done in $SECONDS s"
