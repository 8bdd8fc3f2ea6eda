#!/usr/bin/env bash
# Issue 52's comparison again, with equal tuning: every arm's own settings tuned by the same study (14 trials at
# quick, the first the untuned settings, scored on the validation sets) on top of one student (the learner's
# study's best settings), then each arm at medium from its study's best.json, 5 seeds, final-tested on the
# hand-made, broad and hard sets; everything from one pinned commit, recorded in results/fair_comparison/commit
# by the student step (it stays: later steps, sessions and machines run from it).
#   experiments/fair_comparison/run.sh student      results/fair_comparison/student.json from the learner's
#                                                   finished study, confirmed on three seeds (the config of the
#                                                   best mean in results/tuning/confirm.csv), with the single
#                                                   changes that won added by hand (say so in README)
#   experiments/fair_comparison/run.sh studies      each arm's study, one after another, two trials side by side
#                                                   (hours: start it with nohup ... &; again after a stop: it
#                                                   resumes)
#   experiments/fair_comparison/run.sh lane K       lane K of 2 of the medium runs (the jobs whose index is K-1
#                                                   mod 2), each started or resumed, then final-tested
#   experiments/fair_comparison/run.sh report       the tables (success, distance, falls on the three sets;
#                                                   the hard success within reach, within_reach.csv)
# Arms: random on the box (the reference), random on the target (the hard region), levels, sfl, the open
# generalist; ARMS adds adr and accel if the machine allows.
. "$(dirname "$0")/../pinned_worktree.sh"
out=${OUT:-$root/results/fair_comparison}
arms=${ARMS:-"random random_target levels sfl open-generalist"}
seeds=${SEEDS:-"0 1 2 3 4"}
# The plan's sizes; a try of the script on a tiny budget changes them (and OUT).
trials=${TRIALS:-14} study_budget=${STUDY_BUDGET:-quick} run_budget=${RUN_BUDGET:-medium}

pin_commit() {  # the one commit of this experiment: the first call writes it
  mkdir -p "$out"
  [ -f "$out/commit" ] || git -C "$root" rev-parse HEAD > "$out/commit"
  cat "$out/commit"
}
setup() {  # the pinned worktree, made if it is not there; every step but the usage calls it
  commit=$(pin_commit) || return 1
  pin=$root/outputs/pinned/$commit
  pinned_worktree "$commit" "$pin" >&2
}
in_pin() { (cd "$pin" && . .venv/bin/activate && "$@"); }

algorithm_of() { case $1 in random_target) echo random ;; *) echo "$1" ;; esac; }
arm_config() {  # the arm's own settings on top of the student's: results/fair_comparison/configs/ARM.json
  local arm=$1 extra=""
  case $arm in random_target) extra=$root/runs/hard_comparison/random_on_target.json ;; esac
  mkdir -p "$out/configs"
  python3 - "$out/student.json" "$out/configs/$arm.json" $extra <<'MERGE'
import json, sys
config = json.load(open(sys.argv[1]))
for path in sys.argv[3:]:  # a section (a dict) merges key by key; anything else is replaced
    for key, value in json.load(open(path)).items():
        config[key] = {**config.get(key, {}), **value} if isinstance(value, dict) else value
with open(sys.argv[2] + ".tmp", "w") as stream:
    json.dump(config, stream, indent=1)
    stream.write("\n")
import os; os.replace(sys.argv[2] + ".tmp", sys.argv[2])
MERGE
}

student() {  # read with the learner study's own pinned worktree, so that no pin is written before it ends
  local learner=$root/results/tuning/learner learner_pin=$root/outputs/pinned/3b7e0c3
  pinned_worktree 3b7e0c3 "$learner_pin" >&2 || return 1
  (cd "$learner_pin" && . .venv/bin/activate && python - "$learner") <<'DONE' \
    || { echo "the learner's study has not finished: no student yet" >&2; return 1; }
import sys
import optuna
optuna.logging.set_verbosity(optuna.logging.WARNING)
study = optuna.load_study(study_name="poet-tune", storage=f"sqlite:///{sys.argv[1]}/study.db")
finished = [t for t in study.get_trials(deepcopy=False) if t.state.is_finished() and not t.user_attrs.get("cut_short")]
sys.exit(0 if len(finished) >= 60 else 1)
DONE
  # The stance's width (results/student/quick/stance_*) was measured after the study began: the student waits
  # for those runs' final tests, and takes the stance by hand if it won (README says so).
  local variant seed
  for variant in stance_1cm; do for seed in 0 1 2; do
    [ -f "$root/results/student/quick/$variant/seed_$seed/final_test.csv" ] \
      || { echo "the stance's runs ($variant, seed $seed) are not final-tested yet: no student yet" >&2; return 1; }
  done; done
  [ -f "$out/student.json" ] && { echo "$out/student.json exists: edit it by hand" >&2; return 1; }
  [ -f "$root/results/tuning/confirm.csv" ] \
    || { echo "no results/tuning/confirm.csv: run experiments/tuning/confirm.sh first" >&2; return 1; }
  mkdir -p "$out"
  # The config of the highest mean over the most seeds in confirm.csv: a trial's settings (its config without
  # the validation sets) or, if the untuned baseline wins, no change.
  python3 - "$root/results/tuning/confirm.csv" "$learner/trials" "$out/student.json" <<'PICK' && setup
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
most = max(int(row["seeds"]) for row in rows)
best = max((row for row in rows if int(row["seeds"]) == most), key=lambda row: float(row["mean"]))
config = {}
if best["config"] != "baseline":
    config = json.load(open(f"{sys.argv[2]}/{best['config'].removeprefix('trial_')}.json"))
    for key in ("test_set_file", "broad_test_set_file"):
        config.pop(key, None)
with open(sys.argv[3], "w") as stream:
    json.dump(config, stream, indent=1)
    stream.write("\n")
print(f"the student: {best['config']} (mean {best['mean']} over {most} seeds)")
PICK
}

study() {  # one arm's study, started or resumed
  local arm=$1 dir=$out/tuning/$1 resume=""
  [ -f "$dir/tune.json" ] && resume="--resume"
  arm_config "$arm" || return 1
  mkdir -p "$(dirname "$dir")"
  in_pin poet tune "$(algorithm_of "$arm")" --trials "$trials" --budget "$study_budget" --config "$out/configs/$arm.json" \
    --baseline --workers 2 --seed 0 --out "$dir" $resume >> "$out/tuning/$arm.log" 2>&1
}

one() {  # one medium run from its arm's best settings, started or resumed, then its final test
  local arm=$1 seed=$2 run=$out/$run_budget/$1/seed_$2 best=$out/tuning/$1/best.json
  [ -f "$best" ] || { echo "no $best: the arm's study has not finished" >&2; return 1; }
  pinned_train "$pin" "$run" "$(algorithm_of "$arm")" --budget "$run_budget" --config "$best" --seed "$seed" \
    && pinned_final_test "$pin" "$run"
}

report() {
  local metric set
  for metric in success distance falls; do
    for set in handmade broad hard; do
      in_pin poet compare "$out/$run_budget" --final --test-set $set --metric $metric --reference random \
        --csv "$out/${metric}_$set.csv" > "$out/${metric}_$set.txt" || return 1
    done
  done
  # The hard set's success over the 20 levels within this student's reach beside the whole set's (the four
  # that no run and no specialist solved left out: results/student/within_reach.csv).
  in_pin python experiments/student/within_reach.py "$root/results/student/hard_levels.csv" \
    "$root/results/student/specialists,$root/results/student/specialists_from_levels" "$out/$run_budget"/*/ > "$out/within_reach.csv" || return 1
}

case ${1:-} in
  student) student ;;
  studies|lane|report) [ -f "$out/student.json" ] || { echo "no $out/student.json: run the student step first" >&2
    exit 1; }; setup || exit 1 ;;&
  studies)
    for arm in $arms; do
      echo "$(date -u +%FT%TZ) study: $arm"
      study "$arm" || { echo "$(date -u +%FT%TZ) study $arm failed, see $out/tuning/$arm.log"; exit 1; }
    done ;;
  lane)
    index=0
    for arm in $arms; do
      for seed in $seeds; do
        if [ $((index % 2)) -eq $(( ${2:?lane 1 or 2} - 1 )) ]; then
          echo "$(date -u +%FT%TZ) lane $2: $arm seed $seed"
          one "$arm" "$seed" || echo "$(date -u +%FT%TZ) lane $2: $arm seed $seed failed, see its log"
        fi
        index=$((index + 1))
      done
    done ;;
  report) report ;;
  *) sed -n '2,16p' "$0"; exit 2 ;;
esac
