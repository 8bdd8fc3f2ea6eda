"""poet tune: a study of one algorithm's settings on Optuna, scored on the validation terrains."""

from __future__ import annotations

import math
from pathlib import Path

from poet.cli.common import UserError, budget_names, read_config_object


def cmd_tune(args) -> int:
    from poet.commands.tune import Study

    base = read_config_object(args.config, "config file") if args.config else None
    study = Study(args.algorithm, args.out, trials=args.trials, budget=args.budget, space=args.space, config=base,
                  seed=args.seed, workers=args.workers, address=args.address, resume=args.resume,
                  baseline=args.baseline)
    summary = study.run()
    print(f"done: {summary['trials']} trials of {args.algorithm} at {args.budget} ({summary['complete']} complete, "
          f"{summary['pruned']} pruned, {summary['failed']} failed); study in {args.out}/study.db")
    if "best_trial" in summary:
        print(f"best: trial {summary['best_trial']}, {summary['objective']} {summary['best_value']:.3f}; "
              f"its settings in {args.out}/best.json (poet run {args.algorithm} --config {args.out}/best.json)")
    return 0


def show_study(where) -> int:
    """``poet status`` on a study folder: a row per trial, then how many are finished and the best so far."""
    from poet.commands.tune import OBJECTIVE, RECENT_TRIALS, TuneError, study_status, study_time_left_s
    from poet.records.rundir import LOCK_FILE, being_written

    try:
        status = study_status(where)
    except TuneError as error:
        raise UserError(str(error)) from None
    identity, rows = status["identity"], status["trials"]
    keys = list(identity.get("space", {}))
    short = [key.rsplit(".", 1)[-1] for key in keys]
    names = [s if short.count(s) == 1 else key for s, key in zip(short, keys)]  # the full key where two share a tail
    print(f"study: {identity.get('algorithm')} at {identity.get('budget')}, {len(rows)} trials, seed "
          f"{identity.get('seed')}; objective: {OBJECTIVE}")
    header = f"{'trial':>5}  {'state':<9}{'objective':>10}{'pruned_at':>10}{'env_steps':>17}"
    print(header + "".join(f"{name:>{max(10, len(name) + 2)}}" for name in names))
    for row in rows:
        if row["state"] == "waiting":  # said in the count below
            continue
        objective = "-" if row["objective"] is None or row["state"] == "pruned" else f"{row['objective']:.3f}"
        pruned = "-" if row["pruned_at_step"] is None else str(row["pruned_at_step"])
        steps = f"{row['charged']:,}"
        if row["state"] == "running" and row["budget"]:
            steps += f" ({100 * row['charged'] / row['budget']:.0f}%)"
        line = f"{row['trial']:>5}  {row['state']:<9}{objective:>10}{pruned:>10}{steps:>17}"
        for key, name in zip(keys, names):
            value = row["params"].get(key, "")
            text = f"{value:.4g}" if isinstance(value, float) else str(value)
            line += f"{text:>{max(10, len(name) + 2)}}"
        print(line)
    counts = {state: sum(row["state"] == state for row in rows) for state in
              ("complete", "pruned", "fail", "running", "waiting")}
    cut = ""
    if counts["running"] and not (Path(where) / LOCK_FILE).exists():  # a tuner from before the lock: no telling
        cut = " (a trial the tuner was killed during shows as running until --resume)"
    elif counts["running"] and not being_written(where):  # no tuner holds the study: its trials were cut short
        cut = " (no tuner runs this study now: they were cut short and start again from their checkpoints on --resume)"
    print(f"{counts['complete'] + counts['pruned'] + counts['fail']} of {len(rows)} finished ({counts['complete']} "
          f"complete, {counts['pruned']} pruned, {counts['fail']} failed), {counts['running']} running{cut}, "
          f"{counts['waiting']} waiting")
    complete = [row for row in rows if row["state"] == "complete"]
    if complete:
        best = max(complete, key=lambda row: (row["objective"], -row["trial"]))
        print(f"best so far: trial {best['trial']}, {best['objective']:.3f}")
    if counts["running"] + counts["waiting"]:
        # A trial waits for the trials up to ``lag`` before it, so between one and ``lag`` run at once.
        most = max(1, min(int(identity.get("lag", 1)), counts["running"] + counts["waiting"]))
        slowest = study_time_left_s(rows)  # one at a time; ``most`` at once divides it
        fastest = slowest / most
        between = f"{fastest / 3600:.1f}-{slowest / 3600:.1f}" if most > 1 else f"{slowest / 3600:.1f}"
        side = f"{most} trials side by side to one at a time" if most > 1 else "one trial at a time"
        print("no trial has finished yet to estimate the time left from" if math.isnan(slowest) else
              f"about {between} h left at the pace of the last {RECENT_TRIALS} finished trials, {side} "
              "(each waiting trial as long as the finished ones on average, pruned as often as so far)")
    return 0


def add_parsers(commands) -> None:
    tune = commands.add_parser("tune", help="tune an algorithm's settings on Optuna (TPE, median pruning), each "
                               "trial a poet run scored on validation terrains no test set shares; docs/tuning.md")
    tune.add_argument("algorithm", help="the algorithm whose settings to tune (poet run --list)")
    tune.add_argument("--trials", type=int, required=True, help="trials in the study (more on --resume grows it)")
    tune.add_argument("--budget", default="quick", choices=budget_names(), help="each trial's budget (default quick)")
    tune.add_argument("--out", required=True, metavar="DIR", help="the study's folder: study.db, trials/, best.json")
    tune.add_argument("--space", metavar="FILE", help="the search space: a file or a shipped space's name (learner: "
                      "ARS and the objective's weights; an algorithm's: its own settings); default the algorithm's, "
                      "else the learner's")
    tune.add_argument("--config", metavar="FILE", help="settings every trial starts from (a poet run --config file)")
    tune.add_argument("--seed", type=int, default=0, help="the study's seed: the sampler's and every trial run's")
    tune.add_argument("--workers", type=int, default=1, help="trials side by side, each on one core (default 1)")
    tune.add_argument("--address", help="a Ray cluster HOST:PORT each trial joins instead of running on one core")
    tune.add_argument("--resume", action="store_true", help="go on with the study in DIR")
    tune.add_argument("--baseline", action="store_true", help="trial 0 runs the untuned settings (the budget's, "
                      "under --config), so the study measures what its best has to beat")
    tune.set_defaults(handler=cmd_tune)
