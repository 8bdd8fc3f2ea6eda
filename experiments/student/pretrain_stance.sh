#!/usr/bin/env bash
# Issue 52: the shipped init walks 40% less on flat ground with its feet 1 cm further out
# (results/student/how_it_falls/init_flat_bench.txt), so a stance run from it starts handicapped. This is the
# init's last pre-training phase again with the wider stance: runs/student/pretrain_stance_1cm.json (phase 4's
# settings, 60 iterations, from policies/pretrained/a1_flat.npz, stance_widening 0.01), seed 0, on one core
# without Ray, from the worktree pinned at ef4dfdf (which added the setting); started or resumed.
#   experiments/student/pretrain_stance.sh
# Into results/student/pretrain_stance_1cm with its log beside it; its snapshots are then benched
# (`poet bench policy --policy .../snapshots/*.npz --episodes 20 --seed 1000`) to choose the init of the
# stance runs from it.
. "$(dirname "$0")/../pinned_worktree.sh"
commit=ef4dfdf pin=$root/outputs/pinned/ef4dfdf out=$root/results/student/pretrain_stance_1cm
pinned_worktree $commit "$pin" || exit 1
[ -f "$out/final.npz" ] && exit 0
resume=()
[ -d "$out" ] && resume=(--resume)
(cd "$pin" && . .venv/bin/activate && poet pretrain --out "$out" --config "$root/runs/student/pretrain_stance_1cm.json" \
  --seed 0 --local --no-progress "${resume[@]}" >> "$out.log" 2>&1)
