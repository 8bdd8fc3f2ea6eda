#!/usr/bin/env bash
# The pushes of issue 42 on each final agent of the kick ablation, and on the shipped policy for reference:
# random N(0, 30 N) pushes at every action on flat ground (poet evaluate --pushes, seeds 12 and 13 x 25 episodes,
# the issue's protocol), and one push of 0-6000 N at a random time and direction (poet robustness, 25 episodes a
# level). Run from the project's root with main's poet; writes pushes.csv and robustness/ here.
# usage: experiments/kick_ablation/pushes.sh
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
here=$root/results/kick_ablation  # the runs, and where the tables go
cd "$root"
policies=(policies/pretrained/a1_flat.npz "$here"/kick/seed_*/agents_at_budget/generalist.npz
          "$here"/no_kick/seed_*/agents_at_budget/generalist.npz)
out=$here/pushes.csv
echo "policy,seed,episodes,falls,mean_distance_m" > "$out.tmp"
for policy in "${policies[@]}"; do
  for seed in 12 13; do
    poet evaluate --policy "$policy" --pushes --seed "$seed" --episodes 25 --json 2>/dev/null | python -c '
import json, sys
summary = json.load(sys.stdin)["summary"]
print(",".join(sys.argv[1:3] + [str(summary[key]) for key in ("episodes", "falls", "mean_distance_m")]))
' "${policy#"$PWD/"}" "$seed" >> "$out.tmp" &
  done
  wait
done
{ head -n 1 "$out.tmp"; tail -n +2 "$out.tmp" | sort; } > "$out" && rm "$out.tmp"  # rows in a fixed order
rm -rf outputs/kick_ablation_robustness
args=()
for policy in "${policies[@]}"; do args+=(--policy "$policy"); done
poet robustness "${args[@]}" --tests push --episodes 25 --seed 0 --workers 2 --out outputs/kick_ablation_robustness
mkdir -p "$here/robustness"
cp outputs/kick_ablation_robustness/*.csv outputs/kick_ablation_robustness/*.json "$here/robustness/" 2>/dev/null || true
cp outputs/kick_ablation_robustness/*.png "$here/robustness/" 2>/dev/null || true
ls "$here/robustness"
