#!/usr/bin/env bash
# Issue 52's single-change measurements of the student: domain randomisation on the whole box (`poet run
# random`) at quick, seeds 0-2, each variant one config of runs/student/ on top of today's settings, from a
# worktree pinned at one commit of main, each run on one core without Ray, then its final test (576 episodes:
# hand-made, broad, hard). The reference (no change) is results/hard_comparison/quick/random, seeds 0-4.
#   experiments/student/run.sh lane K     lane K of 2 (the jobs whose index is K-1 mod 2), started or resumed
#   experiments/student/run.sh all        both lanes in the background; again after a stop: it resumes
# Runs go to results/student/quick/VARIANT/seed_SEED with their log beside them.
# The GRU's size (gru_*) came later: those variants run from commit 9f2655c, whose settings are 6c13e7e's; the
# foot contacts (foot_contacts) later still, from 743fa96, whose settings are 9f2655c's with foot_contacts added
# (foot_contacts_prior_0_1, seed 0 only: from 8d902e8, the contacts' statistics starting at mean 0, variance 1).
# The stance's width (stance_1cm: each foot 1 cm further out sideways) from ef4dfdf, which added the setting; its
# other settings resolve as 743fa96's (new keys at their defaults).
. "$(dirname "$0")/../pinned_worktree.sh"
pin_of() {  # the worktree a variant runs from, made if it is not there
  local commit=6c13e7e
  case $1 in gru_*) commit=9f2655c ;; foot_contacts) commit=743fa96 ;; foot_contacts_prior_0_1) commit=8d902e8 ;;
    stance_*) commit=ef4dfdf ;; esac
  pinned_worktree $commit "$root/outputs/pinned/$commit" >&2 || return 1
  echo "$root/outputs/pinned/$commit"
}
variants=${VARIANTS:-"step_0.01 step_0.01_noise_0.02 fall_penalty_30 top_8 population_16 gru_16 gru_32 foot_contacts"}
seeds=${SEEDS:-"0 1 2"}

one() {  # train (or resume) and final-test one run
  local variant=$1 seed=$2 out=$root/results/student/quick/$1/seed_$2 pin
  pin=$(pin_of "$variant") || return 1
  pinned_train "$pin" "$out" random --budget quick --config "$root/runs/student/$variant.json" --seed "$seed" \
    && pinned_final_test "$pin" "$out"
}

case ${1:-} in
  lane)
    index=0
    for variant in $variants; do
      for seed in $seeds; do
        if [ $((index % 2)) -eq $(( ${2:?lane 1 or 2} - 1 )) ]; then
          echo "$(date -u +%FT%TZ) lane $2: $variant seed $seed"
          one "$variant" "$seed" || echo "$(date -u +%FT%TZ) lane $2: $variant seed $seed failed, see its log"
        fi
        index=$((index + 1))
      done
    done ;;
  all)
    mkdir -p "$root/outputs"
    for lane in 1 2; do nohup "$0" lane $lane >> "$root/outputs/student_lane$lane.log" 2>&1 & done ;;
  *) sed -n '2,8p' "$0"; exit 2 ;;
esac
