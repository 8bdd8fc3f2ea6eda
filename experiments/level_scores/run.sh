#!/usr/bin/env bash
# Issue 22's level-score comparison: one robust PLR run at quick with level score SCORE and seed SEED, from a
# worktree pinned at the runs' commit; a run with a run.json is resumed.
# usage: experiments/level_scores/run.sh SCORE SEED [WORKERS]   (WORKERS 1, the default, runs without Ray)
. "$(dirname "$0")/../pinned_worktree.sh"
pin=$root/outputs/pinned/dda3b79
pinned_worktree dda3b79 "$pin" || exit 1
score=$1; seed=$2; workers=${3:-1}
if [ "$workers" = 1 ]; then how="--local"; else how="--workers $workers"; fi
out=$root/results/level_scores/$score/seed_$seed
cd "$pin" && . .venv/bin/activate
if [ -f "$out/run.json" ]; then
  poet run plr --out "$out" --resume $how --no-progress >> "$out.log" 2>&1
else
  mkdir -p "$(dirname "$out")"
  poet run plr --budget quick --config runs/teachers/plr_$score.json --seed "$seed" --out "$out" $how \
    --no-progress > "$out.log" 2>&1
fi
