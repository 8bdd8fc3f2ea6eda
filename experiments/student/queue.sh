#!/usr/bin/env bash
# Issue 52's student measurements still to make, one run after another on one core (the learner's study takes
# two trials side by side beside it): the foot contacts, seeds 0-2; the hard levels' specialists; the GRU of 32
# units, seeds 0-2; then the untuned learner's seeds 1 and 2 for the study's confirmation (they need no finished
# study). Each script skips what has finished and resumes what has started, so this is the command to
# run again after a stop or on a new machine:
#   nohup experiments/student/queue.sh >> outputs/student_queue.log 2>&1 &
here=$(dirname "$0")
VARIANTS=foot_contacts SEEDS="0 1 2" "$here/run.sh" lane 1
VARIANTS=foot_contacts SEEDS="0 1 2" "$here/run.sh" lane 2
"$here/specialists.sh" hard_14 hard_01 hard_02 hard_04 hard_06
VARIANTS=gru_32 SEEDS="0 1 2" "$here/run.sh" lane 1
VARIANTS=gru_32 SEEDS="0 1 2" "$here/run.sh" lane 2
"$here/../tuning/confirm.sh" baseline
# The study's best so far (trial 25) on seeds 1 and 2, before the study ends (confirm.sh trial).
"$here/../tuning/confirm.sh" trial 0025
# The stance's width, 1 cm further out (how_it_falls.py: most falls on bumps are sideways), seeds 0-2, in two lanes
# side by side: the fair comparison's student waits for them. (2 cm did worse than 1 on both trained agents and
# costs the init 58% of its flat distance: not trained.) Then the init's last phase again with the stance.
VARIANTS=stance_1cm SEEDS="0 1 2" "$here/run.sh" lane 1 &
VARIANTS=stance_1cm SEEDS="0 1 2" "$here/run.sh" lane 2 &
wait
"$here/pretrain_stance.sh"
# The specialists again, each from the best walker of the hard comparison (levels at medium, seed 0), the control first.
FROM=levels "$here/specialists.sh" hard_06 hard_14 hard_01 hard_02 hard_04
# Issue 22's unfinished runs (results/plr_terrain_seeds: their checkpoints are in the tree): seeds 0 and 1 resume,
# then the control's missing seed 1 (results/level_scores/regret).
"$here/../plr_terrain_seeds/run.sh" 0
"$here/../plr_terrain_seeds/run.sh" 1
"$here/../level_scores/run.sh" regret 1
