#!/usr/bin/env bash
# Issue 22's level-score comparison: robust PLR at quick with each level score, seeds 0 and 1, as one sweep per
# score, from a worktree pinned at the commit the runs were started with (resumes where a sweep stopped).
# usage: lane.sh SCORE [WORKERS]    (SCORE: learnability, regret or update_norm)
commit=1ec1b42
if [ ! -d /work/teach/.venv ]; then  # a new machine: the worktree at the runs' commit, with its own venv
  git -C /work/main worktree add --detach /work/teach $commit || exit 1
  (cd /work/teach && python3 -m venv .venv && . .venv/bin/activate && pip install -q -e .) || exit 1
fi
cd /work/teach && . .venv/bin/activate
score=$1; workers=${2:-1}
out=/work/main/results/level_scores/$score
if [ -d "$out" ]; then
  poet sweep --algorithms plr --seeds 0,1 --budget quick --config runs/teachers/plr_$score.json --out "$out" \
    --workers "$workers" --no-progress --resume >> "$out.log" 2>&1
else
  poet sweep --algorithms plr --seeds 0,1 --budget quick --config runs/teachers/plr_$score.json --out "$out" \
    --workers "$workers" --no-progress > "$out.log" 2>&1
fi
