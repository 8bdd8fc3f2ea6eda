#!/usr/bin/env bash
# Issue 42's first question: what the 4000 N kick in half the training episodes does. Domain randomisation
# (`random`) at `quick`, with the kick (the curricula's default) and without it (runs/kick_ablation/no_kick.json),
# all else equal, from a worktree pinned at the commit that made runs the same on any CPU (issue 41); a run
# with a run.json is resumed. Each run uses one core without Ray, so two run side by side.
# usage: experiments/kick_ablation/run.sh kick|no_kick SEED, or experiments/kick_ablation/run.sh prepare (the worktree only)
. "$(dirname "$0")/../pinned_worktree.sh"
commit=6898612
pin=$root/outputs/pinned/$commit
pinned_worktree $commit "$pin" || exit 1
arm=$1; seed=$2
case $arm in
  prepare) exit 0 ;;
  kick) config=() ;;
  no_kick) config=(--config "$root/runs/kick_ablation/no_kick.json") ;;
  *) echo "usage: $0 kick|no_kick SEED" >&2; exit 2 ;;
esac
out=$root/results/kick_ablation/$arm/seed_$seed
cd "$pin" && . .venv/bin/activate
if [ -f "$out/run.json" ]; then
  poet run random --out "$out" --resume --local --no-progress >> "$out.log" 2>&1
else
  mkdir -p "$(dirname "$out")"
  poet run random --budget quick "${config[@]}" --seed "$seed" --out "$out" --local --no-progress > "$out.log" 2>&1
fi
