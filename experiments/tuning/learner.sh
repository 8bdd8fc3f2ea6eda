#!/usr/bin/env bash
# Issue 52's study of the learner: poet tune random --space learner, 60 trials at quick, two side by side, from
# a worktree pinned at one commit of main, into results/tuning/learner (committed while it runs; run this again
# after a stop or on a new machine: it resumes). `tidy` leaves each finished trial's run directory only what the
# tables read (run.json, metrics.csv, test.csv, archive.csv): its checkpoint and agents go.
#   experiments/tuning/learner.sh          the study, in the background (log: outputs/tuning_learner.log)
#   experiments/tuning/learner.sh run      the same in the foreground, returning when the study has ended
#                                          (experiments/issue52.sh chains the later steps after it)
#   experiments/tuning/learner.sh tidy     tidy the finished trials (run it before committing)
#   experiments/tuning/learner.sh baseline the untuned learner as a trial runs (seed 0, quick, scored on the
#                                          validation sets), into results/tuning/learner_baseline: what the study
#                                          must beat (poet compare results/tuning/learner_baseline --metric success)
. "$(dirname "$0")/../pinned_worktree.sh"
commit=3b7e0c3
pin=$root/outputs/pinned/$commit
pinned_worktree $commit "$pin" || exit 1
out=$root/results/tuning/learner

tidy() {
  (cd "$pin" && . .venv/bin/activate && python - "$out" <<'PY'
import shutil, sys
from pathlib import Path
import optuna
out = Path(sys.argv[1])
optuna.logging.set_verbosity(optuna.logging.WARNING)
study = optuna.load_study(study_name="poet-tune", storage=f"sqlite:///{out / 'study.db'}")
for trial in study.get_trials(deepcopy=False):
    if trial.state.is_finished() and not trial.user_attrs.get("cut_short") and "index" in trial.user_attrs:
        run = out / "trials" / f"{int(trial.user_attrs['index']):04d}"
        for name in ("agents", "agents_at_budget"):
            shutil.rmtree(run / name, ignore_errors=True)
        for path in [run / "checkpoint.npz", *run.glob("events.out.tfevents.*")]:
            path.unlink(missing_ok=True)
PY
  )
}

baseline() {
  local run=$root/results/tuning/learner_baseline/seed_0
  mkdir -p "$(dirname "$run")"
  (cd "$pin" && . .venv/bin/activate
   if [ -f "$run/run.json" ]; then
     poet run random --out "$run" --resume --local --no-progress >> "$run.log" 2>&1
   else
     poet run random --budget quick --config "$root/runs/student/validation_sets.json" --seed 0 --out "$run" --local \
       --no-progress > "$run.log" 2>&1
   fi)
}

study() {  # the study, started or resumed, until it ends
  mkdir -p "$root/outputs" "$(dirname "$out")"
  local resume=""; [ -f "$out/tune.json" ] && resume="--resume"
  (cd "$pin" && . .venv/bin/activate && poet tune random --space learner --trials 60 --budget quick \
    --workers 2 --seed 0 --out "$out" $resume >> "$root/outputs/tuning_learner.log" 2>&1)
}

case ${1:-} in
  tidy) tidy ;;
  baseline) baseline ;;
  run) study ;;
  "")
    (nohup "$0" run >/dev/null 2>&1 &)
    echo "the study runs in the background; watch it with: poet status $out/trials/NNNN, or $out/trials.csv" ;;
  *) sed -n '2,12p' "$0"; exit 2 ;;
esac
