#!/usr/bin/env bash
# The README's main command: installs the demo's dependencies, builds the demo's binaries, trains the
# quick skill library into models/store/ while the daemon and the client build (skipped when all
# five models are there and load), starts lsp-plannerd on a socket
# under the build folder, plans one paper scenario per domain (NPM, PPM, PM), prints the plans,
# writes their drawings (SVG), verifies every solution by policy rollouts, executes each domain's first
# solution in MuJoCo (trajectory drawing beside the plan's), and stops the daemon.
# Exits non-zero if any step fails. Env: LSP_BUILD_DIR (default build), LSP_STORE (default models/store).
set -euo pipefail
cd "$(dirname "$0")/.."
start_s=$SECONDS
build=${LSP_BUILD_DIR:-build}
store=${LSP_STORE:-models/store}
demo_dir="$build/demo"
step() { printf '\n== %s\n' "$*"; }

# Only what the demo runs: the demo's packages (no libtorch, no test frameworks) and its three binaries;
# scripts/test.sh installs and builds everything.
step "dependencies (the demo's set)"
bash scripts/install-deps.sh --demo
# lsp-train first: the library trains while the daemon and the client compile (the build alone
# leaves a core idle part of the time, and training and compiling together take less wall time than
# one after the other; docs/decisions/first-run.md).
step "build ($build): lsp-train"
LSP_TARGETS="lsp-train" bash scripts/build.sh -DLSP_BUILD_TESTS=OFF
plannerd="$build/planner/daemon/lsp-plannerd"
plan="$build/planner/client/lsp-plan"
train="$build/trainer/lsp_train/lsp-train"
built() { [[ -x "$1" ]] || { echo "demo: $1 was not built (see $build/configure.log)"; exit 1; }; }
built "$train"

step "skill library ($store)"
mapfile -t skills < <("$train" skills)
trained=1
for s in "${skills[@]}"; do
  if [[ ! -f "$store/$s.h5" ]] || ! "$train" info "$s" --store "$store" > /dev/null 2>&1; then trained=0; fi
done
train_pid=""
train_log="$demo_dir/train.log"
# TERM, not INT: on INT lsp-train keeps the last completed iteration's model, which the next run
# would take for a trained one; the store's writes are atomic, so TERM leaves no partial file.
stop_training() { [[ -z "$train_pid" ]] || { kill -TERM "$train_pid" 2> /dev/null || true; wait "$train_pid" 2> /dev/null || true; }; }
trap stop_training EXIT
if ((trained)); then
  echo "all ${#skills[@]} models present and loadable; not training (delete $store/*.h5 to retrain)"
else
  mkdir -p "$store" "$demo_dir"
  echo "training the quick library in the background while lsp-plannerd and lsp-plan build (log: $train_log)"
  "$train" train all --store "$store" --profile quick > "$train_log" 2>&1 &
  train_pid=$!
fi

step "build ($build): lsp-plannerd, lsp-plan"
LSP_TARGETS="lsp-plannerd lsp-plan" bash scripts/build.sh -DLSP_BUILD_TESTS=OFF
built "$plannerd"
built "$plan"

if [[ -n "$train_pid" ]]; then
  step "skill library ($store): training (each skill logs its iterations with an ETA; about 2.5 min on 2 cores)"
  tail -n +1 -f --pid="$train_pid" "$train_log"
  rc=0
  wait "$train_pid" || rc=$?
  train_pid=""
  ((rc == 0)) || { echo "demo: training failed (exit $rc, log: $train_log)"; exit 1; }
fi
"$train" list --store "$store"

step "daemon"
mkdir -p "$demo_dir"
socket="$(cd "$demo_dir" && pwd)/lsp-plannerd.sock"
log="$demo_dir/lsp-plannerd.log"
daemon_pid=""
stop_daemon() {
  [[ -n "$daemon_pid" ]] || return 0
  if kill -0 "$daemon_pid" 2> /dev/null; then
    kill -TERM "$daemon_pid" 2> /dev/null || true
    for _ in $(seq 50); do kill -0 "$daemon_pid" 2> /dev/null || break; sleep 0.1; done
    kill -0 "$daemon_pid" 2> /dev/null && kill -KILL "$daemon_pid" 2> /dev/null
  fi
  wait "$daemon_pid" 2> /dev/null || true
  daemon_pid=""
}
trap 'stop_daemon; stop_training' EXIT
trap 'exit 130' INT TERM
"$plannerd" --store "$store" --domains models/domains --socket "$socket" > "$log" 2>&1 &
daemon_pid=$!
if ! "$plan" --socket "$socket" --wait-ms 30000 status; then
  echo "demo: lsp-plannerd did not answer; its log ($log):"
  cat "$log"
  exit 1
fi

# One scenario per domain, after the paper's Fig. 2. Poses are x,y,z,roll,pitch,yaw in m and rad.
#  npm: the 0.12 x 0.12 x 0.08 box starts flat at (0.5, 0) and must end standing on its side
#       (roll pi/2, 0.06 m high) at (0.55, 0.15): no planar motion turns it over, so the plans push or
#       pull it flush against the wall, pivot it there, and pull it back out (Fig. 2a).
#  ppm: the 0.12 m cube can only be grasped from the side and must end in the hand, lifted to 0.25 m
#       at (0.45, -0.1): push or pull it until it overhangs the table edge, then grasp it from the
#       side (Fig. 2b; flat targets go this way, flipped ones through the wall).
#  pm:  the block lies at (0.9, 0.1), beyond the 0.7 m reach, and must end in the hand at
#       (0.45, 0.1, 0.2): pick the hook, place it behind the block, pull, put the hook down, pick
#       the block (Fig. 2c).
declare -A target=(
  [npm]="0.55,0.15,0.06,pi/2,0,0"
  [ppm]="0.45,-0.1,0.25,0,0,0"
  [pm]="0.45,0.1,0.2,0,0,0"
)
svgs=()
verified=0
solutions=0
executed=0
executions=0
for d in npm ppm pm; do
  step "plan: $d to ${target[$d]} (m, rad)"
  args=(--socket "$socket" --timeout-ms 120000 --domain "$d" --target "${target[$d]}" --solutions 2 --seed 1)
  # --verify: the daemon also rolls the skill policies out along every solution ("verified" column).
  "$plan" plan "${args[@]}" --verify --svg "$demo_dir/$d.svg" | tee "$demo_dir/$d.plan.txt"
  svgs+=("$demo_dir/$d.svg")
  n=$(grep -c '^solution ' "$demo_dir/$d.plan.txt" || true)
  ((n > 0)) || { echo "demo: no plan for $d"; exit 1; }
  for k in $(seq "$n"); do
    step "verify: $d solution $k, step by step"
    # Exit 5: the rollouts did not reach the target. That is a result to show (the quick library's
    # push policy is the weakest), not a failure of the demo; any other non-zero exit is.
    rc=0
    "$plan" verify "${args[@]}" --solution "$k" || rc=$?
    solutions=$((solutions + 1))
    if ((rc == 0)); then verified=$((verified + 1)); elif ((rc != 5)); then exit "$rc"; fi
  done
  step "execute: $d solution 1 in MuJoCo (physics), trajectory drawn to $demo_dir/$d.executed.svg"
  # The plan closed-loop in the physics engine; exit 5 (target not reached) is a result, not a failure.
  rc=0
  "$plan" execute "${args[@]}" --deadline-ms 600000 --replan 2 --svg "$demo_dir/$d.executed.svg" || rc=$?
  svgs+=("$demo_dir/$d.executed.svg")
  executions=$((executions + 1))
  if ((rc == 0)); then executed=$((executed + 1)); elif ((rc != 5)); then exit "$rc"; fi
done

step "status"
"$plan" --socket "$socket" status
stop_daemon
echo
echo "drawings:"
printf '  %s\n' "${svgs[@]}"
echo "verified by policy rollouts: $verified of $solutions solutions"
echo "executed in MuJoCo to the target: $executed of $executions plans"
echo "demo: done in $((SECONDS - start_s)) s"
