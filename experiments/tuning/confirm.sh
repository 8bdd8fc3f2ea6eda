#!/usr/bin/env bash
# Issue 52: the learner's study picks its best on one seed per trial, and one seed's validation score is noisy
# (the untuned learner scored 0.31 to 0.46 at its periodic tests), so the best of 60 single-seed scores flatters
# itself. After the study: the top TOP complete trials' settings and the untuned baseline again at seeds 1 and 2,
# as the trials ran (quick, the validation sets, one core each without Ray, the study's pinned commit), so that
# the student is chosen on three seeds.
#   experiments/tuning/confirm.sh lane K    lane K of 2 (the jobs whose index is K-1 mod 2), each started or resumed
#   experiments/tuning/confirm.sh baseline  the baseline's seeds alone, one after another on one core: they need
#                                           no finished study, so they can run while it does (lanes skip them
#                                           once finished: start the lanes after, never beside it)
#   experiments/tuning/confirm.sh trial NNNN  one trial's seeds, one after another on one core, before the study
#                                           ends (the best so far, most likely among the top TOP at the end: the
#                                           lanes skip them once finished; if it is not, it stays a candidate
#                                           beside them in the table)
#   experiments/tuning/confirm.sh wait      return once every confirmation run has finished (the baseline's, the
#                                           top trials', any trial's confirmed early), whoever runs them
#   experiments/tuning/confirm.sh table     results/tuning/confirm.csv: each config's objective per seed and mean
# Runs go to results/tuning/learner_confirm/trial_NNNN/seed_S and results/tuning/learner_baseline/seed_S.
. "$(dirname "$0")/../pinned_worktree.sh"
commit=3b7e0c3  # the study's (experiments/tuning/learner.sh)
pin=$root/outputs/pinned/$commit
pinned_worktree $commit "$pin" || exit 1
study=$root/results/tuning/learner
top=${TOP:-3}
seeds=${SEEDS:-"1 2"}

top_trials() {  # the indices of the TOP complete trials, best first (ties: the earlier trial)
  (cd "$pin" && . .venv/bin/activate && python - "$study" "$top") <<'TOP'
import sys
import optuna
optuna.logging.set_verbosity(optuna.logging.WARNING)
storage = optuna.storages.RDBStorage(f"sqlite:///file:{sys.argv[1]}/study.db?mode=ro&uri=true", skip_table_creation=True)
trials = optuna.load_study(study_name="poet-tune", storage=storage).get_trials(deepcopy=False)
done = [t for t in trials if t.state.name == "COMPLETE" and "index" in t.user_attrs and not t.user_attrs.get("cut_short")]
done.sort(key=lambda t: (-t.value, t.user_attrs["index"]))
print(" ".join(f"{int(t.user_attrs['index']):04d}" for t in done[: int(sys.argv[2])]))
TOP
}

run_dir() {  # where config (baseline or NNNN) runs at seed S
  if [ "$1" = baseline ]; then echo "$root/results/tuning/learner_baseline/seed_$2"
  else echo "$root/results/tuning/learner_confirm/trial_$1/seed_$2"; fi
}

one() {  # config (baseline or NNNN) at seed S: trained or resumed
  local config=$1 seed=$2 out file
  out=$(run_dir "$config" "$seed")
  if [ "$config" = baseline ]; then file=$root/runs/student/validation_sets.json; else file=$study/trials/$config.json; fi
  pinned_train "$pin" "$out" random --budget quick --config "$file" --seed "$seed"
}

all_finished() {  # every confirmation run there is to make has finished
  local config seed out
  for config in baseline $(top_trials); do
    for seed in $seeds; do run_finished "$pin" "$(run_dir "$config" "$seed")" || return 1; done
  done
  for out in "$root"/results/tuning/learner_confirm/trial_*/seed_*/; do
    [ -d "$out" ] || continue
    run_finished "$pin" "$out" || return 1
  done
}

table() {  # the objective of each run, as the study scores a trial (main's package: poet.commands.tune)
  (cd "$root" && . .venv/bin/activate && python - "$study" "$root/results/tuning" > "$root/results/tuning/confirm.csv") <<'TABLE'
import statistics
import sys
from pathlib import Path
from poet.commands.tune import study_status, trial_scores
study, folder = Path(sys.argv[1]), Path(sys.argv[2])
budget = 1300000
runs = {"baseline": sorted((folder / "learner_baseline").glob("seed_*"))}
for trial in sorted((folder / "learner_confirm").glob("trial_*")):
    runs[trial.name] = [study / "trials" / trial.name.removeprefix("trial_"), *sorted(trial.glob("seed_*"))]
print("config,seeds,objectives,mean")
for config, paths in runs.items():
    scores = [trial_scores(path, budget)[1] for path in paths if (path / "run.json").is_file()]
    scores = [s for s in scores if s is not None]  # a run still going has no score at its budget yet
    if scores:
        print(f"{config},{len(scores)},{' '.join(f'{s:.3f}' for s in scores)},{statistics.mean(scores):.3f}")
TABLE
}

case ${1:-} in
  lane)
    jobs=()
    for config in baseline $(top_trials); do for seed in $seeds; do jobs+=("$config $seed"); done; done
    for index in "${!jobs[@]}"; do
      if [ $((index % 2)) -eq $(( ${2:?lane 1 or 2} - 1 )) ]; then
        echo "$(date -u +%FT%TZ) lane $2: ${jobs[$index]}"
        one ${jobs[$index]} || echo "$(date -u +%FT%TZ) lane $2: ${jobs[$index]} failed, see its log"
      fi
    done ;;
  baseline)
    for seed in $seeds; do
      echo "$(date -u +%FT%TZ) baseline $seed"
      one baseline "$seed" || echo "$(date -u +%FT%TZ) baseline $seed failed, see its log"
    done ;;
  trial)
    [ -f "$study/trials/${2:?trial NNNN}.json" ] || { echo "no trial $2 in $study" >&2; exit 2; }
    for seed in $seeds; do
      echo "$(date -u +%FT%TZ) trial $2 seed $seed"
      one "$2" "$seed" || echo "$(date -u +%FT%TZ) trial $2 seed $seed failed, see its log"
    done ;;
  wait)
    until all_finished; do sleep 300; done ;;
  table) table ;;
  *) sed -n '2,18p' "$0"; exit 2 ;;
esac
