#!/usr/bin/env bash
# Issue 22's level-score comparison: robust PLR at quick with each level score, seeds 0 and 1, two runs at a
# time (one core each, no Ray), seed 0 of every score first; from a worktree pinned at the runs' commit.
# A run with a run.json is resumed. usage: results/level_scores/run.sh
commit=dda3b79
if [ ! -d /work/pin/.venv ]; then  # a new machine: the worktree at the runs' commit, with its own venv
  git -C /work/main worktree add --detach /work/pin $commit || exit 1
  (cd /work/pin && python3 -m venv .venv && . .venv/bin/activate && pip install -q -e .) || exit 1
fi
one() {  # SCORE SEED
  out=/work/main/results/level_scores/$1/seed_$2
  cd /work/pin && . .venv/bin/activate
  if [ -f "$out/run.json" ]; then
    poet run plr --out "$out" --resume --local --no-progress >> "$out.log" 2>&1
  else
    mkdir -p "$(dirname "$out")"
    poet run plr --budget quick --config runs/teachers/plr_$1.json --seed "$2" --out "$out" --local \
      --no-progress > "$out.log" 2>&1
  fi
}
export -f one
printf '%s\n' "learnability 0" "regret 0" "update_norm 0" "learnability 1" "regret 1" "update_norm 1" |
  xargs -P 2 -L 1 bash -c 'one $0 $1'
