"""poet tune: a study of one algorithm's settings on Optuna, scored on the validation terrains."""

from __future__ import annotations

from poet.cli.common import budget_names, read_config_object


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
