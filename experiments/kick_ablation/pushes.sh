#!/usr/bin/env bash
# The pushes of issue 42 (experiments/pushes.sh) on each final agent of the kick ablation, and on the shipped
# policy for reference; writes pushes.csv and robustness/ in results/kick_ablation.
# usage: experiments/kick_ablation/pushes.sh
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
here=$root/results/kick_ablation
exec "$root/experiments/pushes.sh" "$here" policies/pretrained/a1_flat.npz \
  "$here"/kick/seed_*/agents_at_budget/generalist.npz "$here"/no_kick/seed_*/agents_at_budget/generalist.npz
