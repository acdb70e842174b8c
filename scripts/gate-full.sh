#!/usr/bin/env bash
# The full gate tier (make gate-full; docs/gating.md, "Tiers"): every headline figure, run at full
# length and gated against its committed baseline in results/baselines/, with --strict-config.
#
# Usage: scripts/gate-full.sh [--update] [--only PART[,PART...]] [-j N] [--build DIR]
#   --update   re-record the baselines of the parts instead of gating (commit them with the change)
#   --only     run only these parts (default: all)
#   -j N       worker threads for the sweeps (default: nproc)
#   --build    the build folder with src/app/carbench (default: build)
#
# Parts (results in BUILD/gate-full/PART, reports in BUILD/gate-full/PART.gate/):
#   league     scenarios/suites/league.json: 6 controllers x 10 scenarios x 5 seeds (sweep, 300 cases)
#   barn       scenarios/sweeps/barn_gate.json: 40 BARN worlds x 1 seed, lidar-only costmap (sweep)
#   corridors  scenarios/sweeps/corridors.json: 100 generated corridors (sweep)
#   slam_nav   scenarios/suites/slam_nav.json: SLAM, AMCL and navigation scenarios at full length (suite)
#   realdata   the public data beside the repository ($CARBENCH_SHARED_DATA_DIR, default ../shared/data):
#              carbench posegraph on the five shipped g2o graphs (g2o chi2 of the optimum), carbench slam
#              on the Intel, FR079 and MIT-CSAIL logs with eval-relations against their corrected logs
#              (local / global relation errors, loop precision); a suite of data results
# Exit code: 0 every part passed, 1 a part regressed (or failed to run), 2 bad usage.
set -uo pipefail
cd "$(dirname "$0")/.."

usage() {
  sed -n '2,/^set -uo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
}

update=0
only=""
jobs=$(nproc)
build=build
while [[ $# -gt 0 ]]; do
  case "$1" in
    --update) update=1 ;;
    --only) only=${2:-}; shift ;;
    -j) jobs=${2:-}; shift ;;
    --build) build=${2:-}; shift ;;
    -h | --help) usage ;;
    *) echo "gate-full: unknown argument '$1'" >&2; usage ;;
  esac
  shift
done
[[ "$jobs" =~ ^[0-9]+$ ]] || { echo "gate-full: -j '$jobs': a number of threads" >&2; exit 2; }
carbench=$build/src/app/carbench
[[ -x "$carbench" ]] || { echo "gate-full: $carbench is not built (make build, or --build DIR)" >&2; exit 2; }

declare -A kind=([league]=sweep [barn]=sweep [corridors]=sweep [slam_nav]=suite [realdata]=data)
declare -A file=([league]=scenarios/suites/league.json [barn]=scenarios/sweeps/barn_gate.json
                 [corridors]=scenarios/sweeps/corridors.json [slam_nav]=scenarios/suites/slam_nav.json
                 [realdata]="${CARBENCH_SHARED_DATA_DIR:-../shared/data}/slam")
parts=(league barn corridors slam_nav realdata)
if [[ -n "$only" ]]; then
  IFS=, read -r -a parts <<<"$only"
  for p in "${parts[@]}"; do
    [[ -n "${kind[$p]:-}" ]] || { echo "gate-full: --only '$p': unknown part (allowed: league, barn, corridors, slam_nav, realdata)" >&2; exit 2; }
  done
fi

out=$build/gate-full
mkdir -p "$out"
failed=()

# The realdata part into DIR: one folder per graph and log holding its result.json, and suite.json
# (the SLAM outputs themselves go to DIR.work). Returns 1 when a command failed.
run_realdata() {
  local dir=$1 data=${file[realdata]} names=() g log ref work=$1.work
  [[ -d "$data/posegraph" && -d "$data/laser_logs" && -d "$data/reference" ]] ||
    { echo "gate-full: realdata: no public data in $data (set CARBENCH_SHARED_DATA_DIR)" >&2; return 2; }
  rm -rf "$work" && mkdir -p "$dir" "$work"
  for g in input_M3500_g2o input_INTEL_g2o manhattanOlson3500_g2o sesync_MIT sesync_CSAIL; do
    "$carbench" posegraph "$data/posegraph/$g.g2o" --result "$dir/$g" >"$work/$g.log" 2>&1
    [[ $? -le 1 ]] || { echo "gate-full: realdata: posegraph $g failed (log $work/$g.log)" >&2; return 1; }
    names+=("\"$g\"")
  done
  for log in intel:intel-corrected fr079:freiburg-079-corrected mit-csail:csail-corrected; do
    ref=${log#*:}
    log=${log%%:*}
    "$carbench" slam "$data/laser_logs/$log.clf.xz" --out "$work/$log" --quiet --force >"$work/$log.log" 2>&1 &&
      "$carbench" eval-relations "$work/$log/trajectory.tum" --reference "$data/reference/$ref.log.gz" \
        --log "$data/laser_logs/$log.clf.xz" --loops "$work/$log/loops.tsv" --result "$dir/$log" --name "$log" >>"$work/$log.log" 2>&1 ||
      { echo "gate-full: realdata: slam / eval-relations on $log failed (log $work/$log.log)" >&2; return 1; }
    names+=("\"$log\"")
  done
  local IFS=,
  echo "{\"suite\": \"realdata\", \"scenarios\": [${names[*]}]}" >"$dir/suite.json"
}

# Runs PART into DIR (a fresh folder); returns carbench's exit code (1 = a case failed its criteria).
run_part() {
  local part=$1 dir=$2
  rm -rf "$dir"
  if [[ ${kind[$part]} == data ]]; then
    run_realdata "$dir"
  elif [[ ${kind[$part]} == sweep ]]; then
    "$carbench" sweep "${file[$part]}" -j "$jobs" --out "$dir" --quiet
  else
    "$carbench" run "${file[$part]}" --out "$dir" --quiet >/dev/null
  fi
}

# Re-records results/baselines/PART: a suite through `carbench baseline update`, a sweep as its
# folder (cases.jsonl, summary.csv, sweep.json) and realdata as its suite of results, built
# beside the old one and moved into place.
update_part() {
  local part=$1 base=results/baselines/$1
  if [[ ${kind[$part]} == suite ]]; then
    "$carbench" baseline update "${file[$part]}" --out "$base" --force --allow-failing >/dev/null
    return $?
  fi
  run_part "$part" "$base.partial"
  local code=$?
  [[ $code -le 1 ]] || { rm -rf "$base.partial" "$base.partial.work"; return "$code"; }
  rm -rf "$base" "$base.partial.work" && mv "$base.partial" "$base"
}

gate_part() {
  local part=$1 dir=$out/$1
  run_part "$part" "$dir"
  local code=$?
  [[ $code -le 1 ]] || { echo "gate-full: $part: carbench exited $code" >&2; return 1; }
  "$carbench" gate "$dir" --baseline "results/baselines/$part" --strict-config --brief --force --out "$out/$part.gate"
}

start=$SECONDS
for part in "${parts[@]}"; do
  t0=$SECONDS
  if [[ $update -eq 1 ]]; then
    echo "== $part: recording results/baselines/$part from ${file[$part]}"
    update_part "$part" || failed+=("$part")
  else
    echo "== $part: ${file[$part]} against results/baselines/$part"
    gate_part "$part" || failed+=("$part")
  fi
  echo "   $part: $((SECONDS - t0)) s"
done
echo "gate-full: ${#parts[@]} part(s) in $((SECONDS - start)) s on $jobs thread(s); failed: ${failed[*]:-none}"
[[ ${#failed[@]} -eq 0 ]]
