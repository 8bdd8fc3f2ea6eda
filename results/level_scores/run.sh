#!/usr/bin/env bash
# Issue 22's level-score comparison: one robust PLR run at quick with level score SCORE and seed SEED, from a
# worktree pinned at the runs' commit; a run with a run.json is resumed.
# usage: results/level_scores/run.sh SCORE SEED [WORKERS]   (WORKERS 1, the default, runs without Ray)
commit=dda3b79
if [ ! -d /work/pin/.venv ]; then  # a new machine: the worktree at the runs' commit, with its own venv
  git -C /work/main worktree add --detach /work/pin $commit || exit 1
  (cd /work/pin && python3 -m venv .venv && . .venv/bin/activate && pip install -q -e .) || exit 1
fi
score=$1; seed=$2; workers=${3:-1}
if [ "$workers" = 1 ]; then how="--local"; else how="--workers $workers"; fi
out=/work/main/results/level_scores/$score/seed_$seed
cd /work/pin && . .venv/bin/activate
if [ -f "$out/run.json" ]; then
  poet run plr --out "$out" --resume $how --no-progress >> "$out.log" 2>&1
else
  mkdir -p "$(dirname "$out")"
  poet run plr --budget quick --config runs/teachers/plr_$score.json --seed "$seed" --out "$out" $how \
    --no-progress > "$out.log" 2>&1
fi
