"""poet run, poet sweep, poet status: curricula, sweeps of them, and where they stand."""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

from poet.cli.common import DIRS_HELP, UserError, budget_names, cluster, parent, read_config_object


def cmd_run(args) -> int:
    from poet.curricula.engine.loop import CurriculumRun
    from poet.curricula.engine.run_config import BUDGETS, budget_config, resolve
    from poet.curricula.interface.registry import broken, teacher, teachers

    if args.list:
        print(f"algorithms (settings as they run at the {args.budget} budget; --budget B for another):")
        for name, cls in teachers().items():
            print(f"  {name:<17}{cls.description}")
            try:
                own = dataclasses.asdict(resolve(args.budget, algorithms=(name,))[1][name])
            except ValueError as error:  # a teacher whose settings refuse this budget: said, the others listed
                print(f"  {'':<17}settings: cannot run at {args.budget}: {error}")
                continue
            if own:  # its config section's keys at this budget (docs/adding-a-curriculum.md)
                scaled = set(cls.budget_scaled)
                print(f"  {'':<17}settings: " + ", ".join(f"{key}={value!r}" + ("*" if key in scaled else "")
                                                         for key, value in own.items()))
        print("  (* the budget sets it: the teacher's budget_scaled)")
        for why in broken().values():
            print(f"poet: {why}", file=sys.stderr)
        print("budgets (charged env steps; the times they took on the machines here are in docs/curricula.md, "
              "under the budgets' table):")
        for name in BUDGETS:
            config = budget_config(name)
            print(f"  {name:<8}{config.budget_env_steps:>13,} steps  {config.ars_steps} ARS steps per iteration, "
                  f"{config.ars.directions} directions")
        return 0
    if args.algorithm is None or args.out is None:
        raise UserError("give ALGORITHM and --out (or --list)")
    algorithm = teacher(args.algorithm)
    overrides = None
    if args.config:
        overrides = read_config_object(args.config, "config file")
    if args.target is not None:
        if args.algorithm != "ramp":
            raise UserError("--target is for the ramp curriculum only")
        if args.resume:
            raise UserError("a resumed run keeps its target; resume without --target")
        overrides = {**(overrides or {}), "ramp_target": args.target}
    from poet.learner.workers import make_pool

    run = CurriculumRun(algorithm, args.out, budget=args.budget, config_overrides=overrides,
                        seed=args.seed, init_policy=args.init, resume=args.resume,
                        tensorboard=not args.no_tensorboard)
    pool = make_pool(workers=args.workers, address=args.address, local=args.local)
    try:
        state = run.run(pool, progress=not args.no_progress)
    finally:
        pool.close()
    test = state.last_test
    print(f"done: {args.algorithm}, {state.iteration} iterations, {state.budget.charged:,} env steps; "
          f"test set: {test.get('distance', float('nan')):.3f} m, {test.get('falls', '?')} falls; run in {args.out}")
    return 0


def cmd_status(args) -> int:
    from poet.cli.tune import show_study
    from poet.commands.sweep import is_sweep, loop_time_left_s, sweep_progress
    from poet.commands.tune import is_study
    from poet.records.run_folders import RunFolderError, find_run_dirs
    from poet.records.rundir import RUN_FILE, run_progress

    where = Path(args.dir)
    if is_study(where):
        return show_study(where)
    if is_sweep(where):
        rows = sweep_progress(where)  # with the runs not started yet
    else:
        try:
            found = find_run_dirs([where])
        except RunFolderError as error:
            raise UserError(str(error)) from None
        rows = []
        for run in found:
            info = read_config_object(run.path / RUN_FILE, "run file")
            rows.append({"algorithm": run.arm or info.get("algorithm", "?"), "seed": info.get("seed"),
                         **run_progress(run.path)})
    width = max([17] + [len(str(row["algorithm"])) + 2 for row in rows])
    print(f"{'algorithm':<{width}}{'seed':>5}  {'status':<12}{'iterations':>11}{'charged':>12}{'budget':>12}"
          f"{'loop_min':>10}{'last_test_m':>13}{'train_%':>9}{'final_test':>12}")
    for row in rows:
        budget = f"{row['budget']:,}" if row["budget"] else "-"
        print(f"{row['algorithm']:<{width}}{row['seed']!s:>5}  {row['status']:<12}{row['iterations']:>11}"
              f"{row['charged']:>12,}{budget:>12}{row['loop_s'] / 60:>10.1f}{row['last_test_m']:>13.2f}"
              f"{100 * row['train_share']:>9.1f}{'scored' if row['final_tested'] else '-':>12}")
    counts = {status: sum(r["status"] == status for r in rows)
              for status in ("finished", "in progress", "stopped", "pending")}
    if counts["finished"] == len(rows):
        print(f"all {len(rows)} run(s) finished")
        return 0
    left = loop_time_left_s(rows)
    stopped = (f", {counts['stopped']} stopped short of their budget without a checkpoint (--resume starts them "
               "again)") if counts["stopped"] else ""
    pace = ("the finished runs' pace (per algorithm where one has finished)" if counts["finished"] else
            "the pace so far of the runs in progress (their first iterations, a periodic test among them)")
    estimate = (f"about {left / 3600:.1f} h of loop time left at {pace}" if not math.isnan(left) else
                "no run has charged a step yet to estimate the time left from")
    print(f"{counts['finished']} of {len(rows)} finished, {counts['in progress']} in progress{stopped}, "
          f"{counts['pending']} pending; {estimate}")
    return 0


def cmd_sweep(args) -> int:
    from poet.commands.sweep import Sweep, parse_seeds

    config = {}
    if args.config:
        config = read_config_object(args.config, "sweep config")
    sweep = Sweep(args.out, algorithms=[a.strip() for a in args.algorithms.split(",") if a.strip()],
                  seeds=parse_seeds(args.seeds), budget=args.budget, config=config, resume=args.resume)
    if all(s["status"] == "finished" for s in sweep.status()):
        # Nothing left to run: no Ray instance, no cluster connection.
        print(f"done: all {len(sweep.runs)} runs had already finished in {args.out}; nothing left to run")
        return 0
    if args.address:
        from poet.learner.workers import check_cluster_address, start_ray

        check_cluster_address(args.address)
        cpus = start_ray(address=args.address)
        import ray

        ray.shutdown()  # each run joins the cluster itself
        statuses = sweep.run_on_cluster(args.address, workers=args.workers, cpus=cpus, progress=not args.no_progress,
                                        tensorboard=not args.no_tensorboard)
    else:
        from poet.learner.workers import make_pool

        pool = make_pool(workers=args.workers, local=args.local)
        try:
            statuses = sweep.run_here(pool, progress=not args.no_progress, tensorboard=not args.no_tensorboard)
        finally:
            pool.close()
    done = sum(s["status"] == "finished" for s in statuses)
    print(f"done: {done} of {len(statuses)} runs finished in {args.out}; "
          f"compare them with: poet plot compare {args.out} --out compare.png")
    return 0


def add_parsers(commands) -> None:
    run = commands.add_parser("run", help="run a curriculum (an outer loop of the thesis) from the pre-trained policy",
                              parents=[cluster(), parent("resume", "no-progress", "no-tensorboard")])
    run.add_argument("algorithm", nargs="?", help="a curriculum, a baseline or a teacher of the literature, built in "
                     "or from an installed package: --list names them all")
    run.add_argument("--out", help="run directory (never overwritten without --resume)")
    run.add_argument("--budget", default="quick", choices=budget_names(), help="the budget (default quick; see --list)")
    run.add_argument("--config", help="JSON file overriding the budget's settings (docs/curricula.md)")
    run.add_argument("--seed", type=int, help="run seed (default 0)")
    run.add_argument("--init", metavar="POLICY", help="start from this policy file (default: the shipped pre-trained one)")
    run.add_argument("--target", metavar="ENC", help="ramp only: the target terrain, 8 comma-separated values in [0,1]")
    run.add_argument("--list", action="store_true", help="list the algorithms and budgets")
    run.set_defaults(handler=cmd_run)

    sweep = commands.add_parser("sweep", help="run every (algorithm, seed) of a grid, one run directory each, "
                                "resumable; with --address, the runs side by side on the cluster, --workers each",
                                parents=[cluster(), parent("no-progress", "no-tensorboard")])
    sweep.add_argument("--algorithms", required=True, help="comma-separated algorithms (poet run --list)")
    sweep.add_argument("--seeds", default="0", help="run seeds: a range like 0-4 or a list like 0,1,5")
    sweep.add_argument("--budget", default="quick", choices=budget_names(), help="the budget (default quick; see "
                       "poet run --list)")
    sweep.add_argument("--out", required=True, help="sweep directory (never overwritten without --resume)")
    sweep.add_argument("--config", help="JSON: curriculum keys for all, and per-algorithm sections (docs/workflow.md)")
    sweep.add_argument("--resume", action="store_true", help="finish the sweep in --out (finished runs are skipped)")
    sweep.set_defaults(handler=cmd_sweep)

    status = commands.add_parser("status", help="where a sweep or a run stands: each run's steps, loop time, "
                                 "last test, and the loop time left; on a poet tune study, its trials (reads only)")
    status.add_argument("dir", help=DIRS_HELP)
    status.set_defaults(handler=cmd_status)
