#!/usr/bin/env bash
# The pushes of issue 42 (experiments/pushes.sh) on the final agents at BUDGET of the ARMs named (all arms
# without any), and on the shipped policy for reference: does recovery from pushes last through training
# without the kick? Writes pushes.csv, robustness/ and push_falls.csv (push_falls.py) in
# results/hard_comparison/tables/BUDGET.
# usage: experiments/hard_comparison/pushes.sh [BUDGET [ARM ...]]
#   medium by default: 10 runs, about 10 minutes on 2 cores; `quick levels random_target` for the same arms at quick
set -euo pipefail
here_script=$(cd "$(dirname "$0")" && pwd)
root=$(git -C "$here_script" rev-parse --show-toplevel)
budget=${1:-medium}
[ $# -gt 0 ] && shift
here=$root/results/hard_comparison
shopt -s nullglob
agents=()
if [ $# -eq 0 ]; then agents=("$here/$budget"/*/seed_*/agents_at_budget/generalist.npz)
else for name in "$@"; do agents+=("$here/$budget/$name"/seed_*/agents_at_budget/generalist.npz); done; fi
[ ${#agents[@]} -gt 0 ] || { echo "pushes.sh: no final agent of ${*:-any arm} under $here/$budget" >&2; exit 2; }
"$root/experiments/pushes.sh" "$here/tables/$budget" policies/pretrained/a1_flat.npz "${agents[@]}"
python "$here_script/push_falls.py" "$budget"
