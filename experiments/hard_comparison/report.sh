#!/usr/bin/env bash
# The tables of issue 42's comparison from its finished runs, with main's poet: the final agents scored again
# (poet final-test: 192 hand-made, 240 broad and 144 hard episodes each), then distance, success and falls on
# each test set against domain randomisation on the target (random_target), each terrain of each set alone,
# beyond quick the same arms' quick runs beside them on the hard set (final_*_hard_by_budget.csv), learning
# curves on the hand-made set, how many of each run's training terrains lie in the hard region and why.py's
# tables (which terrain features the differences follow, the two random arms' training),
# into tables/BUDGET/. Unfinished runs are left out (named on stderr), so a report can be made while the
# comparison runs. usage: experiments/hard_comparison/report.sh [BUDGET] (quick by default)
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
here=$root/results/hard_comparison  # the runs, and where the tables go
budget=${1:-quick}
shopt -s nullglob
runs=("$here/$budget"/*/seed_*)
runs=("${runs[@]%.log}")
dirs=()
for run in $(printf '%s\n' "${runs[@]}" | sort -u); do
  if poet status "$run" 2>/dev/null | grep -q "^all 1 run(s) finished"; then dirs+=("$run")
  else echo "report.sh: $run left out (not finished)" >&2; fi
done
[ ${#dirs[@]} -gt 0 ] || { echo "report.sh: no finished run in $here/$budget" >&2; exit 2; }
out=$here/tables/$budget
mkdir -p "$out"
cd "$root"  # runs/ and the pre-trained policy
poet final-test "${dirs[@]}" --workers 2
# random_target and random are both `random`; poet compare labels them by the config they differ in (region),
# and random_target plainly `random` where it is the only one (medium)
box=$(printf '%s\n' "${dirs[@]}" | grep -c "/random/seed_" || true)  # runs of random on the whole box
if [ "$box" -gt 0 ]; then reference="random (region=hard)"; else reference=random; fi
for metric in distance success falls; do  # with each terrain alone: final_METRIC_per_terrain.csv
  poet compare "${dirs[@]}" --final --per-terrain --metric "$metric" --reference "$reference" \
    --csv "$out/final_$metric.csv" --out "$out/final_$metric.png"
done
# and against domain randomisation on the whole box, the other plain baseline, where it ran (not at medium)
if [ "$box" -gt 0 ]; then
  for metric in distance falls; do
    poet compare "${dirs[@]}" --final --test-set hard --metric "$metric" --reference "random (region=none)" \
      --csv "$out/final_${metric}_hard_vs_random_box.csv"
  done
fi
# beyond quick, what the larger budget bought: the same arms' quick runs beside them, each at its own budget
if [ "$budget" != quick ]; then
  quick_runs=()
  for run in "${dirs[@]}"; do
    quick_runs+=("$here/quick/$(basename "$(dirname "$run")")"/seed_*/)
  done
  quick_runs=($(printf '%s\n' "${quick_runs[@]%/}" | sort -u))
  for metric in distance falls; do
    poet compare "${dirs[@]}" "${quick_runs[@]}" --final --test-set hard --metric "$metric" \
      --reference "random (budget=$budget)" --csv "$out/final_${metric}_hard_by_budget.csv"
  done
fi
# how they got there: the periodic hand-made tests over charged env steps (the runs do not test on the hard set
# while they train)
for metric in distance falls; do
  poet plot compare "${dirs[@]}" --metric "$metric" --out "$out/curves_$metric.png" --csv "$out/curves_$metric.csv"
done
# where each run trained: its archive entries inside the hard region (entries, not steps)
echo "variant,seed,entries,in_hard_region" > "$out/training_in_hard_region.csv"
for run in "${dirs[@]}"; do
  seed=${run##*/seed_}; variant=$(basename "$(dirname "$run")")
  poet archive "$run" --region hard 2>&1 >/dev/null | awk -v v="$variant" -v s="$seed" '/lie in region/ {print v "," s "," $3 "," $1}'
done >> "$out/training_in_hard_region.csv"
poet status "$here/$budget" > "$out/status.txt"
# where every arm started: the pre-trained policy on the hard set, 3 terrain seeds x 2 episodes per terrain as in
# the final test (its own episode seeds)
poet evaluate --policy policies/pretrained/a1_flat.npz --test-set hard --terrain-seeds 3 --episodes 2 \
  > "$out/pretrained_on_hard.txt"
# where the arms differ on the hard set and why (terrain features, the baselines' training, the levels reached)
python "$root/experiments/hard_comparison/why.py" "$budget" "$reference"
