#!/usr/bin/env bash
# Issue 22's test of why robust PLR trails: plr at quick with 4 terrain seeds per level
# (runs/teachers/plr_regret_seeds4.json), against results/level_scores/regret (1 seed per level, the default),
# from a worktree pinned at the commit that added the config; a run with a run.json is resumed.
# usage: experiments/plr_terrain_seeds/run.sh SEED [WORKERS]   (WORKERS 1, the default, runs without Ray)
. "$(dirname "$0")/../pinned_worktree.sh"
pin=$root/outputs/pinned/f6e6fb4
pinned_worktree f6e6fb4 "$pin" || exit 1
seed=$1; workers=${2:-1}
if [ "$workers" = 1 ]; then how="--local"; else how="--workers $workers"; fi
out=$root/results/plr_terrain_seeds/seeds4/seed_$seed
cd "$pin" && . .venv/bin/activate
if [ -f "$out/run.json" ]; then
  poet run plr --out "$out" --resume $how --no-progress >> "$out.log" 2>&1
else
  mkdir -p "$(dirname "$out")"
  poet run plr --budget quick --config runs/teachers/plr_regret_seeds4.json --seed "$seed" --out "$out" $how \
    --no-progress > "$out.log" 2>&1
fi
