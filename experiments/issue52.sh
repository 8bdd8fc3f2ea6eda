#!/usr/bin/env bash
# Issue 52's plan after the single changes, in order, on two cores: the learner's study, its confirmation on
# three seeds, the student, each arm's own study, the comparison's medium runs and its tables. Every step skips
# what has finished and resumes what has started, so this is the one command to start at each session (beside
# experiments/student/queue.sh, which runs on a third process):
#   nohup experiments/issue52.sh >> outputs/issue52.log 2>&1 &
# It stops at the first step that fails (each step's own log says why) and at the student step when
# results/fair_comparison/student.json is not there yet and cannot be made (the study unfinished).
here=$(cd "$(dirname "$0")" && pwd)
step() { echo "$(date -u +%FT%TZ) $*"; }

step "the learner's study"
"$here/tuning/learner.sh" run || exit 1
step "its confirmation"
"$here/tuning/confirm.sh" lane 1 & "$here/tuning/confirm.sh" lane 2 & wait
root=$(git -C "$here" rev-parse --show-toplevel)
for trial in "$root"/results/tuning/learner_confirm/trial_*; do  # a trial confirmed early, if no longer in the top
  [ -d "$trial" ] && "$here/tuning/confirm.sh" trial "${trial##*_}"
done
"$here/tuning/confirm.sh" wait  # runs the student queue holds (trial 25's) finish there
"$here/tuning/confirm.sh" table || exit 1
if [ ! -f "$root/results/fair_comparison/student.json" ]; then
  step "the student"
  "$here/fair_comparison/run.sh" student || exit 1
fi
step "each arm's study"
"$here/fair_comparison/run.sh" studies || exit 1
step "the comparison's runs"
"$here/fair_comparison/run.sh" lane 1 & "$here/fair_comparison/run.sh" lane 2 & wait
step "the tables"
"$here/fair_comparison/run.sh" report
