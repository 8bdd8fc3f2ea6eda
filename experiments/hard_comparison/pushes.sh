#!/usr/bin/env bash
# The pushes of issue 42 (experiments/pushes.sh) on each finished run's final agent at BUDGET, and on the
# shipped policy for reference: does recovery from pushes last through training without the kick? Writes
# pushes.csv and robustness/ in results/hard_comparison/tables/BUDGET.
# usage: experiments/hard_comparison/pushes.sh [BUDGET]   (medium by default: 10 runs, about 15 minutes on 2 cores)
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
budget=${1:-medium}
here=$root/results/hard_comparison
shopt -s nullglob
agents=("$here/$budget"/*/seed_*/agents_at_budget/generalist.npz)
[ ${#agents[@]} -gt 0 ] || { echo "pushes.sh: no final agent under $here/$budget" >&2; exit 2; }
exec "$root/experiments/pushes.sh" "$here/tables/$budget" policies/pretrained/a1_flat.npz "${agents[@]}"
