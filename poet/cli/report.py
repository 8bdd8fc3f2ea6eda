"""poet report: one HTML page of runs and sweeps, self-contained in its folder."""

from __future__ import annotations

from poet.cli.common import DIRS_HELP, LABEL_HELP, UserError


def cmd_report(args) -> int:
    from poet.commands.report import write_report

    if args.reps is not None and args.reps < 1:
        raise UserError("--reps must be at least 1")
    if args.workers < 1:
        raise UserError("--workers must be at least 1")
    page = write_report(args.dirs, args.out, across_inits=args.across_inits, rollouts=not args.no_rollouts,
                        reps=args.reps, seed=args.seed, workers=args.workers, reference=args.reference,
                        labels=args.label)
    print(f"wrote {page}")
    return 0


def add_parsers(commands) -> None:
    report = commands.add_parser("report", help="one self-contained HTML page of runs and sweeps: what ran, the "
                                 "comparisons, learning curves, archives, a rollout of each algorithm's best agent")
    report.add_argument("dirs", nargs="+", metavar="DIR", help=DIRS_HELP)
    report.add_argument("--out", required=True, metavar="FOLDER",
                        help="the report's folder (FOLDER/index.html); new, empty or an earlier report")
    report.add_argument("--reference", metavar="ARM", help="the arm the others are compared with (default random "
                        "where an arm has that label, else the first arm, said at the top of the page)")
    report.add_argument("--label", action="append", metavar="NAME", help=LABEL_HELP)
    report.add_argument("--across-inits", action="store_true",
                        help="compare runs from different init policies, each label naming its init")
    report.add_argument("--no-rollouts", action="store_true", help="leave out the GIF of each algorithm's best agent")
    report.add_argument("--reps", type=int, help="bootstrap replicates of the IQM intervals (default poet compare's)")
    report.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
    report.add_argument("--workers", type=int, default=2, help="processes rendering the rollouts (default 2)")
    report.set_defaults(handler=cmd_report)
