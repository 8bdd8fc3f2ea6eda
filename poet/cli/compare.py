"""poet compare, poet final-test, poet plot compare: algorithms side by side at equal env steps."""

from __future__ import annotations

import math
from pathlib import Path

from poet.cli.common import DIRS_HELP, LABEL_HELP, UserError, cluster, write_csv


def cmd_compare(args) -> int:
    import numpy as np
    import pandas as pd

    from poet.analysis.comparisons import (
        DEFAULT_REFERENCE,
        available_test_sets,
        compare,
        load_comparison,
        per_terrain,
        performance_profiles,
    )
    from poet.analysis.metrics import COMPARE_METRICS
    from poet.analysis.plots import plot_comparison

    if args.reps < 1:
        raise UserError("--reps must be at least 1")
    runs, at_steps = load_comparison(args.dirs, at_steps=args.at_steps, across_inits=args.across_inits,
                                     final=args.final, labels=args.label)
    types = tuple(t.strip() for t in args.types.split(",") if t.strip()) if args.types is not None else None
    test_sets = [args.test_set] if args.test_set else available_test_sets(runs)
    if not test_sets:
        raise UserError("the runs share no test set")
    arms = list(dict.fromkeys(run["label"] for run in runs))
    if args.reference is None and DEFAULT_REFERENCE not in arms:
        print(f"reference: {arms[0]}, the first arm given, since no arm is labelled {DEFAULT_REFERENCE} "
              "(choose another with --reference)")
    tables, figures, places = [], [], []
    for test_set in test_sets:
        table, matrices, terrains = compare(runs, metric=args.metric, test_set=test_set, at_steps=at_steps,
                                            reference=args.reference, seed=args.seed, reps=args.reps,
                                            across_inits=args.across_inits, types=types)
        tables.append(table)
        top = max(float(np.max(m)) for m in matrices.values())
        taus = np.linspace(0.0, 1.0 if args.metric != "distance" else max(top, 1e-9), 41)
        figures.append((test_set, table, performance_profiles(matrices, taus, seed=args.seed), taus))
        _print_comparison(table, len(terrains), final=args.final, own_budget=bool(runs[0].get("at_own_budget")))
        if args.per_terrain:
            place = per_terrain(matrices, terrains, table["reference"].iloc[0],
                                higher_is_better=COMPARE_METRICS[args.metric][1])
            _print_per_terrain(place)
            places.append(place.assign(test_set=test_set, metric=args.metric))
    if args.csv:
        write_csv(pd.concat(tables, ignore_index=True), args.csv)
        print(f"wrote {args.csv}")
        if places:
            path = Path(args.csv).with_name(Path(args.csv).stem + "_per_terrain.csv")
            write_csv(pd.concat(places, ignore_index=True), path)
            print(f"wrote {path}")
    if args.out:
        for path in plot_comparison(figures, args.out, metric=args.metric):
            print(f"wrote {path}")
    return 0


def cmd_final_test(args) -> int:
    from poet.analysis.runs import find_runs
    from poet.commands.final_tests import FinalTestSettings, final_test, taken_settings
    from poet.learner.workers import make_pool
    from poet.records.rundir import FINAL_TEST

    try:
        settings = FinalTestSettings(handmade_seeds=args.terrain_seeds, broad_seeds=args.broad_terrain_seeds,
                                     episodes=args.episodes, hard_seeds=args.hard_terrain_seeds)
    except ValueError as error:
        raise UserError(str(error)) from None
    runs = [found.path for found in find_runs(args.dirs)]
    ready = [run for run in runs if (run / "agents_at_budget").is_dir()]
    for run in runs:
        if run not in ready:
            print(f"{run}: not at its budget yet, left for later")
    if not ready:
        raise UserError("no run has reached its budget (agents_at_budget/): nothing to score")
    pool = None
    try:
        for run in ready:
            if pool is None and taken_settings(run / FINAL_TEST) != settings:
                pool = make_pool(workers=args.workers, address=args.address, local=args.local)
            result = final_test(run, pool, settings)
            done = "already scored" if result["skipped"] else "extended by the hard set" if result["extended"] else "scored"
            print(f"{run}: {done}, {result['episodes']} episodes: "
                  f"{result['distance']:.3f} m, success {result['success']:.2f}, {result['falls']} falls "
                  f"({run / FINAL_TEST})")
    finally:
        if pool is not None:
            pool.close()
    print(f"done: compare them with: poet compare {' '.join(map(str, args.dirs))} --final")
    return 0


def _print_comparison(table, terrains: int, *, final: bool = False, own_budget: bool = False) -> None:
    from poet.analysis.metrics import COMPARE_METRICS

    first = table.iloc[0]
    lower = "" if COMPARE_METRICS[first["metric"]][1] else ", lower is better"
    source = "the agents at the budget, by final_test.csv" if final else "each run's last test at or before them"
    at = "at each run's budget" if own_budget else f"at {int(first['at_steps'])} charged env steps"
    print(f"{first['test_set']} test set, {first['metric']}{lower}, {at} ({source}), {terrains} terrains"
          f"{'' if first['types'] == 'all' else ' of ' + first['types'] + ' alone'}; IQM over runs x terrains and "
          f"P(algorithm better than {first['reference']}), 95% stratified bootstrap intervals; updates: the share "
          "of charged env steps that went into ARS updates")
    width = max(len(str(a)) for a in table["algorithm"]) + 2
    one_run = set(table.loc[table["runs"] == 1, "algorithm"])
    for row in table.itertuples():
        steps = (f"{row.env_steps_min / 1e6:.2f}M" if row.env_steps_min == row.env_steps_max
                 else f"{row.env_steps_min / 1e6:.2f}-{row.env_steps_max / 1e6:.2f}M")
        # With one run per terrain the bootstrap has nothing to resample: a point, not an interval.
        alone = row.runs == 1 or (row.reference in one_run)
        better = ("  (reference)" if math.isnan(getattr(row, "improvement", math.nan))
                  else f"  P(better) {row.improvement:.2f}" + (" (one run: no interval)" if alone else
                                                                f" [{row.improvement_low:.2f}, {row.improvement_high:.2f}]"))
        interval = "(one run: no interval)" if row.runs == 1 else f"[{row.iqm_low:.3f}, {row.iqm_high:.3f}]"
        updates = "" if math.isnan(row.update_share) else f"  updates {100 * row.update_share:.0f}%"
        print(f"  {row.algorithm:<{width}}{row.runs} run{'s' if row.runs != 1 else ' '} at {steps:<12} "
              f"IQM {row.iqm:.3f} {interval}  mean {row.mean:.3f}{better}{updates}")


def _print_per_terrain(place) -> None:
    """Terrains as rows, each algorithm's mean over runs, and P(better than the reference) beside it."""
    labels = list(dict.fromkeys(place["algorithm"]))
    width = max(len(t) for t in place["terrain"]) + 2
    print("  per terrain: mean over runs (P(better than the reference) on that terrain alone); "
          + ", ".join(f"[{k}] {label}" for k, label in enumerate(labels, 1)))
    print("  " + " " * width + "".join(f"{f'[{k}]':>14}" for k in range(1, len(labels) + 1)))
    for terrain, rows in place.groupby("terrain", sort=False):
        cells = []
        for row in rows.set_index("algorithm").loc[labels].itertuples():
            better = getattr(row, "improvement", math.nan)
            cells.append(f"{row.mean:.3f}" + ("" if math.isnan(better) else f" ({better:.2f})"))
        print(f"  {terrain:<{width}}" + "".join(f"{cell:>14}" for cell in cells))


def cmd_plot_compare(args) -> int:
    from poet.analysis.curves import compare_table
    from poet.analysis.plots import plot_compare, plot_compare_per_terrain

    if args.reps < 1:
        raise UserError("--reps must be at least 1")
    table, summaries = compare_table(args.dirs, labels=args.label, metric=args.metric, x=args.x,
                                     per_terrain=args.per_terrain,
                                     exclude_terrains=args.exclude_terrain, test_set=args.test_set, reps=args.reps,
                                     past_budget=args.past_budget)
    if args.per_terrain:
        plot_compare_per_terrain(table, summaries, args.out, x=args.x, metric=args.metric, log_x=args.log_x,
                                 test_set=args.test_set, past_budget=args.past_budget)
    else:
        plot_compare(table, summaries, args.out, x=args.x, metric=args.metric, log_x=args.log_x,
                     excluded=args.exclude_terrain, test_set=args.test_set, past_budget=args.past_budget)
    if args.csv:
        write_csv(table, args.csv)
    running = sum(not s["finished"] for s in summaries)
    print(f"wrote {args.out}: {len(summaries)} runs of {len(set(s['algorithm'] for s in summaries))} arm(s)"
          + (f", {running} still in progress" if running else "") + (f"; table in {args.csv}" if args.csv else ""))
    return 0


def add_parsers(commands, plots) -> None:
    from terrains.test_set import RUN_TEST_SETS, TEST_SETS

    stats = commands.add_parser("compare", help="algorithms at equal charged env steps: IQM, probability of "
                                "improvement and performance profiles with 95%% stratified bootstrap intervals")
    stats.add_argument("dirs", nargs="+", metavar="DIR", help=DIRS_HELP)
    stats.add_argument("--label", action="append", metavar="NAME", help=LABEL_HELP)
    stats.add_argument("--metric", default="distance", choices=["distance", "success", "falls"],
                       help="distance, success or falls (default distance)")
    stats.add_argument("--test-set", choices=tuple(TEST_SETS),
                       help="one test set (default: every one all the runs were tested on); hard only with --final "
                       "(the runs do not test on it while they train; poet final-test does)")
    stats.add_argument("--at-steps", type=int, help="charged env steps to compare at: each run's last test at or "
                       "before them (default: the smallest budget among the runs)")
    stats.add_argument("--reference", metavar="ARM", help="the arm the others are compared with (default random "
                       "where an arm has that label, else the first)")
    stats.add_argument("--across-inits", action="store_true", help="compare runs from different init policies, "
                       "each algorithm labelled with its init policy's file name (the question of one init "
                       "against another)")
    stats.add_argument("--types", help="only the test terrains made of these terrain types alone, e.g. "
                       "steps,stairs (one or more of them, no other type)")
    stats.add_argument("--per-terrain", action="store_true", help="also each terrain alone: every algorithm's "
                       "mean over runs and P(better than the reference) there (with --csv, FILE_per_terrain.csv)")
    stats.add_argument("--final", action="store_true", help="score each run by its final_test.csv (its agents at "
                       "the budget on many test episodes: poet final-test) instead of its own tests; runs of "
                       "different budgets each at its own (labelled by budget) unless --at-steps")
    stats.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
    stats.add_argument("--reps", type=int, default=10_000, help="bootstrap replicates of the IQM (default 10000; "
                       "the probability of improvement and the profiles take 2000)")
    stats.add_argument("--out", help="PNG file of the interval estimates (beside it *_profile.png)")
    stats.add_argument("--csv", help="write the table here")
    stats.set_defaults(handler=cmd_compare)

    final = commands.add_parser("final-test", help="score runs' agents at their budget on many test episodes, "
                                "into final_test.csv (for poet compare --final)", parents=[cluster()])
    final.add_argument("dirs", nargs="+", metavar="DIR", help=DIRS_HELP)
    final.add_argument("--terrain-seeds", type=int, default=8, help="terrain seeds per hand-made terrain (default 8)")
    final.add_argument("--broad-terrain-seeds", type=int, default=2,
                       help="terrain seeds per broad terrain (default 2)")
    final.add_argument("--hard-terrain-seeds", type=int, default=3,
                       help="terrain seeds per terrain of the hard set (default 3; 0 leaves the hard set out)")
    final.add_argument("--episodes", type=int, default=2, help="episodes per terrain seed (default 2)")
    final.set_defaults(handler=cmd_final_test)

    curves = plots.add_parser("compare", help="test-set curves of runs and sweeps: IQM over seeds x terrains and "
                              "its 95%% stratified bootstrap interval per algorithm")
    curves.add_argument("dirs", nargs="+", metavar="DIR", help=DIRS_HELP)
    curves.add_argument("--out", required=True, help="PNG file to write")
    curves.add_argument("--label", action="append", metavar="NAME", help=LABEL_HELP)
    curves.add_argument("--x", default="env_steps", choices=["env_steps", "update_steps", "iteration", "wall_time"],
                        help="x axis: charged env steps (default), the charged steps that went into ARS updates, "
                             "iteration or loop time")
    curves.add_argument("--metric", default="distance", choices=["reward", "distance", "success", "falls"],
                        help="reward, distance (default), success or falls")
    curves.add_argument("--test-set", default="handmade", choices=tuple(RUN_TEST_SETS),
                        help="the test set the curves are on (default handmade)")
    curves.add_argument("--reps", type=int, default=500, help="bootstrap replicates of the bands (default 500)")
    curves.add_argument("--per-terrain", action="store_true", help="one panel per test terrain")
    curves.add_argument("--past-budget", action="store_true", help="also the tests after each run's budget (runs "
                        "made before their budget test existed have none at it; named in the title)")
    curves.add_argument("--log-x", action="store_true",
                        help="symmetric-log x axis (a long run beside short ones); x = 0 stays in view")
    curves.add_argument("--csv", help="also write the aggregated table here")
    curves.add_argument("--exclude-terrain", action="append", default=[], metavar="NAME",
                        help="leave this test terrain out (repeatable)")
    curves.set_defaults(handler=cmd_plot_compare)
