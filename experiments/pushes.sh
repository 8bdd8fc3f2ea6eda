#!/usr/bin/env bash
# Issue 42's pushes on policy files: random N(0, 30 N) pushes at every action on flat ground (poet evaluate
# --pushes, seeds 12 and 13 x 25 episodes, the issue's protocol) into OUT/pushes.csv, and one push of 0-6000 N
# at a random time and direction (poet robustness --tests push, 25 episodes a level) into OUT/robustness/.
# Run with main's poet; the experiments' pushes.sh scripts name the policies.
# usage: experiments/pushes.sh OUT POLICY [POLICY ...]
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
out=${1:?usage: $0 OUT POLICY [POLICY ...]}; shift
[ $# -gt 0 ] || { echo "usage: $0 OUT POLICY [POLICY ...]" >&2; exit 2; }
cd "$root"
mkdir -p "$out"
table=$out/pushes.csv
echo "policy,seed,episodes,falls,mean_distance_m" > "$table.tmp"
pids=()
for policy in "$@"; do
  for seed in 12 13; do
    poet evaluate --policy "$policy" --pushes --seed "$seed" --episodes 25 --json | python -c '
import json, sys
summary = json.load(sys.stdin)["summary"]
print(",".join(sys.argv[1:3] + [str(summary[key]) for key in ("episodes", "falls", "mean_distance_m")]))
' "${policy#"$PWD/"}" "$seed" >> "$table.tmp" &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid"; done  # a bare wait would hide a failed evaluation (a missing row)
  pids=()
done
{ head -n 1 "$table.tmp"; tail -n +2 "$table.tmp" | sort; } > "$table" && rm "$table.tmp"  # rows in a fixed order
scratch=$root/outputs/pushes_robustness
rm -rf "$scratch"
args=()
for policy in "$@"; do args+=(--policy "$policy"); done
poet robustness "${args[@]}" --tests push --episodes 25 --seed 0 --workers 2 --out "$scratch"
mkdir -p "$out/robustness"
cp "$scratch"/*.csv "$scratch"/*.json "$scratch"/*.png "$out/robustness/" 2>/dev/null || true
ls "$out/robustness"
