"""The ``poet`` command line."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
from pathlib import Path


class UserError(Exception):
    """Bad input from the user: printed as one line, exit status 2."""


def _write_csv(frame, path) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    frame.to_csv(path, index=False)


def parse_encoding(text: str) -> list[float]:
    from terrains import validate_encoding

    try:
        values = [float(part) for part in text.replace(" ", "").split(",") if part != ""]
    except ValueError:
        raise UserError(f"encoding {text!r} must be 8 comma-separated numbers in [0, 1]") from None
    try:
        return [float(v) for v in validate_encoding(values)]
    except ValueError as error:
        raise UserError(str(error)) from None


# --------------------------------------------------------------------- commands
def read_config_object(path, what: str) -> dict:
    """A JSON object from the file ``path`` (a one-line error naming it as ``what`` otherwise)."""
    from terrains.test_set import read_json

    document = read_json(path, what)
    if not isinstance(document, dict):
        raise UserError(f"{what} {path} must hold a JSON object")
    return document


def cmd_terrain_render(args) -> int:
    from terrains import heightfield, load_encodings, named_test_set
    from terrains.render import render_heightmaps

    items = []
    if args.test_set:
        items += named_test_set(args.test_set)
    if args.encodings:
        items += load_encodings(args.encodings)
    for text in args.encoding:
        items.append({"name": text, "encoding": parse_encoding(text), "seed": args.seed})
    if not items:
        raise UserError("give at least one encoding, --encodings FILE or --test-set")
    pictures = []
    for item in items:
        label = f"{item['name']}  seed {item['seed']}\n[" + ", ".join(f"{v:.2f}" for v in item["encoding"]) + "]"
        pictures.append((label, heightfield(item["encoding"], item["seed"])))
    path = render_heightmaps(pictures, args.out)
    print(f"wrote {path} ({len(pictures)} terrains)")
    return 0


def cmd_terrain_sample(args) -> int:
    from terrains.test_set import draw_broad_test_set

    out = Path(args.out)
    if out.exists():
        raise UserError(f"{out} exists; choose another --out")
    terrains = draw_broad_test_set(args.count, seed=args.seed, first_terrain_seed=args.first_terrain_seed)
    document = {"version": 1, "description": (
        f"Broad held-out test terrains: {args.count} encodings drawn by 'poet terrain sample --count {args.count} "
        f"--seed {args.seed} --first-terrain-seed {args.first_terrain_seed}' (terrains.test_set.draw_broad_test_set: "
        "k of the four types present, k uniform in 1..4, the k types uniform among subsets of that size, their "
        "parameters uniform in [0, 1]). Never trained on."), "seed": args.seed, "terrains": terrains}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {out} ({len(terrains)} terrains)")
    return 0


def cmd_rollout(args) -> int:
    from envs import A1TerrainEnv
    from poet.rollout import ZeroPolicy, run_episode

    encoding = parse_encoding(args.encoding)
    env = A1TerrainEnv(encoding=encoding, terrain_seed=args.seed, reward=args.reward)
    result = run_episode(env, ZeroPolicy(), seed=args.seed, frames_dir=args.frames)
    env.close()
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(f"encoding  {', '.join(f'{v:g}' for v in encoding)}  seed {args.seed}")
    print(f"distance  {result.distance:.3f} m along x in {result.steps} steps ({result.steps / 60:.2f} s)")
    print(f"fell      {result.fell}")
    print(f"reward    {result.reward:.3f}")
    for name, value in result.reward_parts.items():
        print(f"  {name:<18}{value:+.4f}")
    if args.frames:
        print(f"frames in {args.frames}")
    return 0


def cmd_pretrain(args) -> int:
    from poet.config import load_config
    from poet.pretrain import PretrainConfig, Pretraining
    from poet.workers import make_pool

    config = load_config(PretrainConfig, args.config) if args.config else None
    if args.init:
        if args.resume:
            raise UserError("--init starts a new run; a resumed run keeps its own start")
        config = dataclasses.replace(config or PretrainConfig(), init_policy=args.init)
    run = Pretraining(args.out, config=config, seed=args.seed, iterations=args.iterations, resume=args.resume)
    pool = make_pool(workers=args.workers, address=args.address, local=args.local)
    try:
        state = run.run(pool, progress=not args.no_progress)
    finally:
        pool.close()
    print(f"done: {state['iteration']} iterations, {state['env_steps']} env steps, "
          f"best eval reward {state['best_eval_reward']:.3f}; policies in {args.out}")
    return 0


def cmd_run(args) -> int:
    from poet.curricula.engine.loop import CurriculumRun
    from poet.curricula.engine.run_config import (
        BUDGETS,
        MEASURED_ELSEWHERE,
        MEASURED_MINUTES,
        STARTUP_MINUTES,
        budget_config,
        seconds_per_million_steps,
    )
    from poet.curricula.interface.registry import broken, teacher, teachers

    if args.list:
        print("algorithms:")
        for name, cls in teachers().items():
            print(f"  {name:<17}{cls.description}")
            own = dataclasses.asdict(cls.Settings())
            if own:  # its config section's keys and defaults (docs/adding-a-curriculum.md)
                print(f"  {'':<17}settings: " + ", ".join(f"{key}={value!r}" for key, value in own.items()))
        for why in broken().values():
            print(f"poet: {why}", file=sys.stderr)
        print("budgets (charged env steps; minutes on both workers of the benchmarks' machine, where `poet bench env` "
              "gives about 1,900 env steps/s: scale by your own; docs/curricula.md):")
        for name in BUDGETS:
            steps = budget_config(name).budget_env_steps
            measured = {alg: m for (alg, budget), m in MEASURED_MINUTES.items() if budget == name}
            text = ", ".join([f"{alg} {m:,.1f}" for alg, m in measured.items()]
                             + [f"{alg} {m:,.1f} {machine}" for (alg, budget), (m, machine) in
                                MEASURED_ELSEWHERE.items() if budget == name])
            print(f"  {name:<8}{steps:>13,} steps  estimate {STARTUP_MINUTES + steps / 1e6 * seconds_per_million_steps(name) / 60:,.1f} min"
                  + (f"; measured (min): {text}" if text else ""))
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
    from poet.workers import make_pool

    run = CurriculumRun(algorithm, args.out, budget=args.budget, config_overrides=overrides,
                        seed=args.seed, init_policy=args.init, resume=args.resume)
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
    from poet.rundir import RUN_FILE, run_progress
    from poet.sweep import SWEEP_FILE, is_sweep, loop_time_left_s, sweep_progress

    where = Path(args.dir)
    if is_sweep(where):
        rows = sweep_progress(where)
    elif (where / RUN_FILE).is_file():
        info = read_config_object(where / RUN_FILE, "run file")
        rows = [{"algorithm": info.get("algorithm", "?"), "seed": info.get("seed"), **run_progress(where)}]
    elif where.is_dir() and (found := sorted(path.parent for path in where.rglob(RUN_FILE))):
        # A folder of runs (an experiment's lanes): each run named by the folder above it, so that two variants
        # of one algorithm stay apart.
        rows = []
        for run in found:
            info = read_config_object(run / RUN_FILE, "run file")
            name = str(run.parent.relative_to(where)) if run.parent != where else info.get("algorithm", "?")
            rows.append({"algorithm": name, "seed": info.get("seed"), **run_progress(run)})
    else:
        raise UserError(f"{where} is neither a sweep directory ({SWEEP_FILE}), a run directory ({RUN_FILE}) nor "
                        "a folder of runs")
    width = max([17] + [len(str(row["algorithm"])) + 2 for row in rows])
    print(f"{'algorithm':<{width}}{'seed':>5}  {'status':<12}{'iterations':>11}{'charged':>12}{'budget':>12}"
          f"{'loop_min':>10}{'last_test_m':>13}{'train_%':>9}")
    for row in rows:
        budget = f"{row['budget']:,}" if row["budget"] else "-"
        print(f"{row['algorithm']:<{width}}{row['seed']!s:>5}  {row['status']:<12}{row['iterations']:>11}"
              f"{row['charged']:>12,}{budget:>12}{row['loop_s'] / 60:>10.1f}{row['last_test_m']:>13.2f}"
              f"{100 * row['train_share']:>9.1f}")
    counts = {status: sum(r["status"] == status for r in rows) for status in ("finished", "in progress", "pending")}
    if counts["finished"] == len(rows):
        print(f"all {len(rows)} run(s) finished")
        return 0
    left = loop_time_left_s(rows)
    print(f"{counts['finished']} of {len(rows)} finished, {counts['in progress']} in progress, {counts['pending']} "
          "pending; " + (f"about {left / 3600:.1f} h of loop time left at the finished runs' pace (per algorithm "
                         "where one has finished)" if not math.isnan(left) else "no run has finished yet to estimate "
                         "the time left from"))
    return 0


def cmd_sweep(args) -> int:
    from poet.sweep import Sweep, parse_seeds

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
        from poet.workers import check_cluster_address, start_ray

        check_cluster_address(args.address)
        cpus = start_ray(address=args.address)
        import ray

        ray.shutdown()  # each run joins the cluster itself
        statuses = sweep.run_on_cluster(args.address, workers=args.workers, cpus=cpus, progress=not args.no_progress)
    else:
        from poet.workers import make_pool

        pool = make_pool(workers=args.workers, local=args.local)
        try:
            statuses = sweep.run_here(pool, progress=not args.no_progress)
        finally:
            pool.close()
    done = sum(s["status"] == "finished" for s in statuses)
    print(f"done: {done} of {len(statuses)} runs finished in {args.out}; "
          f"compare them with: poet plot compare {args.out} --out compare.png")
    return 0


def cmd_plot_compare(args) -> int:
    from poet.analysis import compare_table, find_runs
    from poet.plots import plot_compare, plot_compare_per_terrain

    if args.reps < 1:
        raise UserError("--reps must be at least 1")
    table, summaries = compare_table(find_runs(args.dirs), metric=args.metric, x=args.x, per_terrain=args.per_terrain,
                                     exclude_terrains=args.exclude_terrain, test_set=args.test_set, reps=args.reps,
                                     past_budget=args.past_budget)
    if args.per_terrain:
        plot_compare_per_terrain(table, summaries, args.out, x=args.x, metric=args.metric, log_x=args.log_x,
                                 test_set=args.test_set, past_budget=args.past_budget)
    else:
        plot_compare(table, summaries, args.out, x=args.x, metric=args.metric, log_x=args.log_x,
                     excluded=args.exclude_terrain, test_set=args.test_set, past_budget=args.past_budget)
    if args.csv:
        _write_csv(table, args.csv)
    running = sum(not s["finished"] for s in summaries)
    print(f"wrote {args.out}: {len(summaries)} runs of {len(set(s['algorithm'] for s in summaries))} algorithm(s)"
          + (f", {running} still in progress" if running else "") + (f"; table in {args.csv}" if args.csv else ""))
    return 0


def cmd_compare(args) -> int:
    import numpy as np
    import pandas as pd

    from poet.compare import (
        COMPARE_METRICS,
        available_test_sets,
        compare,
        load_comparison,
        per_terrain,
        performance_profiles,
    )
    from poet.plots import plot_comparison

    if args.reps < 1:
        raise UserError("--reps must be at least 1")
    runs, at_steps = load_comparison(args.dirs, at_steps=args.at_steps, across_inits=args.across_inits,
                                     final=args.final)
    types = tuple(t.strip() for t in args.types.split(",") if t.strip()) if args.types is not None else None
    test_sets = [args.test_set] if args.test_set else available_test_sets(runs)
    if not test_sets:
        raise UserError("the runs share no test set")
    tables, figures, places = [], [], []
    for test_set in test_sets:
        table, matrices, terrains = compare(runs, metric=args.metric, test_set=test_set, at_steps=at_steps,
                                            reference=args.reference, seed=args.seed, reps=args.reps,
                                            across_inits=args.across_inits, types=types)
        tables.append(table)
        top = max(float(np.max(m)) for m in matrices.values())
        taus = np.linspace(0.0, 1.0 if args.metric != "distance" else max(top, 1e-9), 41)
        figures.append((test_set, table, performance_profiles(matrices, taus, seed=args.seed), taus))
        _print_comparison(table, len(terrains), final=args.final)
        if args.per_terrain:
            place = per_terrain(matrices, terrains, table["reference"].iloc[0],
                                higher_is_better=COMPARE_METRICS[args.metric][1])
            _print_per_terrain(place)
            places.append(place.assign(test_set=test_set, metric=args.metric))
    if args.csv:
        _write_csv(pd.concat(tables, ignore_index=True), args.csv)
        print(f"wrote {args.csv}")
        if places:
            path = Path(args.csv).with_name(Path(args.csv).stem + "_per_terrain.csv")
            _write_csv(pd.concat(places, ignore_index=True), path)
            print(f"wrote {path}")
    if args.out:
        for path in plot_comparison(figures, args.out, metric=args.metric):
            print(f"wrote {path}")
    return 0


def cmd_final_test(args) -> int:
    from poet.analysis import find_runs
    from poet.final_test import FINAL_TEST, FinalTestSettings, final_test, taken_settings
    from poet.workers import make_pool

    try:
        settings = FinalTestSettings(handmade_seeds=args.terrain_seeds, broad_seeds=args.broad_terrain_seeds,
                                     episodes=args.episodes, hard_seeds=args.hard_terrain_seeds)
    except ValueError as error:
        raise UserError(str(error)) from None
    runs = find_runs(args.dirs)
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


def _print_comparison(table, terrains: int, *, final: bool = False) -> None:
    from poet.compare import COMPARE_METRICS

    first = table.iloc[0]
    lower = "" if COMPARE_METRICS[first["metric"]][1] else ", lower is better"
    source = "the agents at the budget, by final_test.csv" if final else "each run's last test at or before them"
    print(f"{first['test_set']} test set, {first['metric']}{lower}, at {int(first['at_steps'])} charged env steps "
          f"({source}), {terrains} terrains"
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


def _archive_run(run_dir):
    from poet.analysis import read_archive

    archive = read_archive(run_dir)
    info = json.loads((Path(run_dir) / "run.json").read_text())
    return archive, int(info.get("seed", 0)), info


def _archive_options_conflict(args) -> str | None:
    """The first pair of `poet archive` options that cannot go together, said as a message; None if none."""
    views = [flag for flag, given in (("--lineage", args.lineage is not None), ("--by-type", args.by_type),
                                      ("--render", bool(args.render))) if given]
    if len(views) > 1:
        return f"{views[0]} and {views[1]} are different views; give one"
    ignored = {"--lineage": ("--sort", "--status", "--csv", "--top"), "--by-type": ("--sort", "--top"),
               "--render": ("--csv",)}.get(views[0] if views else None, ("--top",))
    given = {"--sort": args.sort != "created", "--status": args.status is not None, "--csv": bool(args.csv),
             "--top": args.top is not None}
    for flag in ignored:
        if given[flag]:
            return f"{flag} has no effect " + (f"with {views[0]}" if views else "without --render")
    return None


def cmd_archive(args) -> int:
    from poet.analysis import archive_table, lineage
    from poet.curricula.parts.environment import Environment
    from poet.plots import plot_archive_gallery
    from terrains import ENCODING_NAMES

    conflict = _archive_options_conflict(args)
    if conflict:
        raise UserError(conflict)
    archive, run_seed, info = _archive_run(args.run)
    if args.lineage is not None:
        chain = lineage(archive, args.lineage)
        table = archive_table(archive.set_index("env_id").loc[[int(r["env_id"]) for r in chain]].reset_index())
        order = {int(r["env_id"]): i for i, r in enumerate(chain)}
        table = table.sort_values("env_id", key=lambda ids: ids.map(order))
        print(table.to_string(index=False))
        root = chain[-1]
        flat = all(float(root[name]) == 0.0 for name in ENCODING_NAMES)
        print(f"{len(chain) - 1} generation(s) back to env {int(root['env_id'])}" + (" (flat ground)" if flat else ""))
        return 0
    if args.by_type:
        from poet.analysis import archive_by_type

        summary = archive_by_type(archive, status=args.status)
        if summary.empty:
            raise UserError("no env in the archive matches; nothing to summarise")
        if args.csv:
            _write_csv(summary, args.csv)
        print(summary.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        print("mean height parameter of each type over the entries of each dominant type; entries, not steps")
        return 0
    table = archive_table(archive, sort=args.sort, status=args.status)
    if args.render:
        top = table.head(args.top) if args.top else table
        if top.empty:
            raise UserError("no env in the archive matches; nothing to render")
        seeds_per_env = int(info.get("config", {}).get("terrain_seeds_per_env", 4))
        rows = []
        for row in archive.set_index("env_id").loc[top["env_id"]].reset_index().to_dict("records"):
            env = Environment.make(int(row["env_id"]), [float(row[n]) for n in ENCODING_NAMES], run_seed=run_seed,
                                   seeds_per_env=seeds_per_env)
            rows.append({**row, "terrain_seed": env.terrain_seeds[0]})
        plot_archive_gallery(rows, args.render)
        print(f"wrote {args.render}: {len(rows)} envs (sorted by {args.sort}), each on its first training terrain seed")
        return 0
    if args.csv:
        _write_csv(table, args.csv)
    import pandas as pd

    with pd.option_context("display.max_rows", None, "display.width", 200):
        print(table.to_string(index=False))
    return 0


def cmd_plot_archive(args) -> int:
    from poet.plots import plot_archive_spread

    archive, _, _ = _archive_run(args.run)
    plot_archive_spread(archive, args.out)
    print(f"wrote {args.out}: {len(archive)} envs")
    return 0


def cmd_render(args) -> int:
    from poet.render import render_gif

    encoding = parse_encoding(args.encoding)
    summary = render_gif(args.policy, encoding, args.out, seed=args.seed, fps=args.fps, width=args.width,
                         terrain_seed=args.terrain_seed, seconds=args.seconds)
    print(f"wrote {args.out}: {summary['frames']} frames at {args.fps} fps, {summary['bytes'] / 1e6:.2f} MB; "
          f"the robot walked {summary['distance']:.2f} m" + (" and fell" if summary["fell"] else ""))
    return 0


def cmd_robustness(args) -> int:
    from poet.robustness import DEFAULT_LEVELS, check_levels, plot_test, policy_labels, run_suite, summarise, write_rows
    from policies.files import load_policy

    tests = [t.strip() for t in args.tests.split(",") if t.strip()]
    levels = {}
    for test in tests:
        levels[test] = check_levels(test, DEFAULT_LEVELS.get(test, ()))
    for text in args.levels or []:
        test, _, values = text.partition("=")
        if test not in levels:
            raise UserError(f"--levels {text!r}: {test!r} is not one of the tests run ({', '.join(tests)})")
        try:
            levels[test] = check_levels(test, [float(v) for v in values.split(",")])
        except ValueError as error:
            raise UserError(str(error) if "level" in str(error) else f"--levels {text!r}: give TEST=v1,v2,...") from None
    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    policies = []
    for path, label in zip(args.policy, policy_labels(args.policy)):
        params, stats, _ = load_policy(path)
        policies.append((label, params, stats))
    out = Path(args.out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise UserError(f"{out} is not empty; give a new --out")
    from poet.workers import make_pool

    pool = make_pool(workers=args.workers, address=args.address, local=args.local)
    try:
        rows = run_suite(pool, policies, levels=levels, episodes=args.episodes, seed=args.seed)
    finally:
        pool.close()
    out.mkdir(parents=True, exist_ok=True)
    write_rows(rows, out / "robustness.csv")
    summary = summarise(rows)
    summary.to_csv(out / "summary.csv", index=False)
    (out / "suite.json").write_text(json.dumps({"policies": [str(p) for p in args.policy], "levels": levels,
                                                "episodes": args.episodes, "seed": args.seed}, indent=2))
    for test in levels:
        plot_test(summary, test, out / f"robustness_{test}.png")
    print(f"wrote {out}: {len(rows)} episodes; robustness.csv, summary.csv and one plot per test ({', '.join(levels)})")
    width = max(len(label) for label, _, _ in policies) + 2
    for (policy, test), own in summary.groupby(["policy", "test"], sort=False):
        print(f"  {policy:<{width}}{test:<10} survival {own['survival'].mean():.2f}, "
              f"distance {own['mean_distance_m'].mean():.2f} m (mean over levels)")
    return 0


def _terrains_from_args(args) -> list[dict]:
    from terrains import load_encodings, named_test_set

    chosen = [bool(args.encoding), bool(args.encodings), bool(args.test_set)]
    if sum(chosen) > 1:
        raise UserError("give at most one of --encoding, --encodings and --test-set")
    if args.test_set:
        return named_test_set(args.test_set)
    if args.encodings:
        return load_encodings(args.encodings)
    text = args.encoding or "0,0,0,0,0,0,0,0"
    return [{"name": "flat" if text == "0,0,0,0,0,0,0,0" else text, "encoding": parse_encoding(text), "seed": args.seed}]


def cmd_evaluate(args) -> int:
    from poet.evaluate import evaluate_policy_file

    if (args.push_force is None) != (args.push_time is None):
        raise UserError("--push-force and --push-time go together")
    if args.episodes < 1 or args.terrain_seeds < 1:
        raise UserError("--episodes and --terrain-seeds must be at least 1")
    heading_gain = args.heading_gain
    if args.yaw_rate is not None:
        if heading_gain not in (None, 0.0):
            raise UserError("--yaw-rate turns the heading loop off; leave out --heading-gain or give 0")
        if not math.isfinite(args.yaw_rate):
            raise UserError("--yaw-rate must be a finite number (rad/s)")
        heading_gain = 0.0
    if heading_gain is not None and not (math.isfinite(heading_gain) and heading_gain >= 0):
        raise UserError("--heading-gain must be a number at least 0")
    report = evaluate_policy_file(
        args.policy, _terrains_from_args(args), episodes=args.episodes, seed=args.seed, pushes=args.pushes,
        push_force=args.push_force, push_time=args.push_time, friction=args.friction, frames_dir=args.frames,
        terrain_seeds=args.terrain_seeds, heading_gain=heading_gain, yaw_rate=args.yaw_rate or 0.0,
    )
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"{'terrain':<16}{'t_seed':>7}{'seed':>6}{'distance_m':>12}{'fell':>7}{'steps':>7}{'reward':>10}{'heading_deg':>13}")
    for row in report["episodes"]:
        print(f"{row['terrain'][:15]:<16}{row['terrain_seed']:>7}{row['seed']:>6}{row['distance_m']:>12.3f}{str(row['fell']):>7}"
              f"{row['steps']:>7}{row['reward']:>10.3f}{row['final_heading_deg']:>13.1f}")
    summary = report["summary"]
    print(f"summary: mean distance {summary['mean_distance_m']:.3f} m, falls {summary['falls']}/{summary['episodes']}, "
          f"mean reward {summary['mean_reward']:.3f}, final |heading| median {summary['median_abs_heading_deg']:.1f} "
          f"max {summary['max_abs_heading_deg']:.1f} deg, mean |yaw rate - command| "
          f"{summary['mean_abs_yaw_rate_error']:.3f} rad/s")
    return 0


def cmd_policy_migrate(args) -> int:
    from policies.migrate import migrate_policy_file

    metadata = migrate_policy_file(args.policy, args.out)
    source = metadata["migrated_from"]
    if source["exact"]:
        how = "acts exactly as the old one did; it ignores the yaw-rate command until trained on it"
    else:
        how = ("acts as the old one did while on course; it used its heading input, which v3 no longer has "
               "(the heading loop sets a yaw-rate command instead, which it ignores until trained on it)")
    print(f"wrote {args.out}: {source['observation_version']} -> {metadata['observation_version']}, {how}")
    return 0


def cmd_plot_pretrain(args) -> int:
    from poet.plots import chain_metrics, plot_metrics_frame

    frame = chain_metrics(args.metrics)  # read once, for the figure and the CSV
    path = plot_metrics_frame(frame, args.out, window=args.window)
    if args.write_csv:
        _write_csv(frame, args.write_csv)
        print(f"wrote {args.write_csv}")
    print(f"wrote {path}")
    return 0


def _print_report(result: dict, as_json: bool) -> int:
    if as_json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:<24}{value}")
    return 0


def cmd_bench_ars(args) -> int:
    from poet.bench import bench_ars

    if args.rounds < 1 or args.directions < 1 or args.bare_episodes < 2:
        raise UserError("--rounds and --directions must be at least 1, --bare-episodes at least 2")
    return _print_report(bench_ars(directions=args.directions, episodes_seed=args.seed, rounds=args.rounds,
                                   bare_episodes=args.bare_episodes), args.json)


def cmd_bench_policy(args) -> int:
    from poet.bench import bench_policy

    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    from policies import PRETRAINED_FLAT

    if args.heading_gain is not None and not (math.isfinite(args.heading_gain) and args.heading_gain > 0):
        raise UserError("--heading-gain must be a positive number")
    policies = args.policy or [PRETRAINED_FLAT]
    if len(policies) == 1:
        return _print_report(bench_policy(policies[0], episodes=args.episodes, seed=args.seed,
                                          heading_gain=args.heading_gain), args.json)
    # Several policies (choosing among snapshots): one line each, as they finish.
    for policy in policies:
        report = bench_policy(policy, episodes=args.episodes, seed=args.seed, heading_gain=args.heading_gain)
        if args.json:
            print(json.dumps(report), flush=True)
        else:
            print(f"{report['policy']}: flat {report['flat']['mean_distance_m']:.2f} m, falls: flat "
                  f"{report['flat']['falls']}, random pushes {report['random_pushes']['falls']}, strong push "
                  f"{report['strong_push']['falls']} of {args.episodes}; flat |heading| median "
                  f"{report['flat']['median_abs_heading_deg']:.1f} max {report['flat']['max_abs_heading_deg']:.1f} deg; "
                  f"|yaw rate error| at +-0.5: {report['tracking']['+0.50']['mean_abs_error']:.3f}, "
                  f"{report['tracking']['-0.50']['mean_abs_error']:.3f} rad/s; all goals met: {all(report['goals_met'].values())}", flush=True)
    return 0


def cmd_bench_gait(args) -> int:
    from poet.bench import bench_gait
    from policies import PRETRAINED_FLAT

    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    return _print_report(bench_gait(args.policy or PRETRAINED_FLAT, episodes=args.episodes, seed=args.seed), args.json)


def cmd_bench_curriculum(args) -> int:
    from poet.bench import bench_curriculum

    if args.pairs < 1:
        raise UserError("--pairs must be at least 1")
    return _print_report(bench_curriculum(pairs=args.pairs, workers=args.workers, seed=args.seed), args.json)


def cmd_bench_grid(args) -> int:
    from poet.bench import bench_grid

    if args.episodes < 1:
        raise UserError("--episodes must be at least 1")
    overrides = None
    if args.config:
        overrides = read_config_object(args.config, "config file")
    report = bench_grid(policy_path=args.policy, episodes=args.episodes, workers=args.workers, seed=args.seed,
                        grid_file=args.grid, config_overrides=overrides)
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"{'cell':<14}{'score':>8}{'distance_m':>12}{'falls':>7}")
    for row in report["cells"]:
        print(f"{row['name']:<14}{row['score']:>8.2f}{row['distance_m']:>12.3f}{row['falls']:>4}/{report['episodes_per_cell']}")
    return 0


def cmd_bench_env(args) -> int:
    from poet.bench import bench_env

    return _print_report(bench_env(steps=args.steps, rounds=args.rounds), args.json)


# --------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    from terrains.test_set import RUN_TEST_SETS, TEST_SETS

    test_set_names = tuple(TEST_SETS)  # the shipped ones, for the commands that take terrains
    run_test_set_names = tuple(RUN_TEST_SETS)  # the ones runs are tested on, for the commands that read runs
    parser = argparse.ArgumentParser(prog="poet", description="Open-ended curriculum learning of legged locomotion.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    terrain = commands.add_parser("terrain", help="terrain tools").add_subparsers(
        dest="terrain_command", required=True, metavar="SUBCOMMAND"
    )
    render = terrain.add_parser("render", help="draw heightmaps of encodings to a PNG")
    render.add_argument("encoding", nargs="*", help="8 comma-separated values in [0,1]")
    render.add_argument("--seed", type=int, default=0, help="terrain seed for encodings given here")
    render.add_argument("--test-set", nargs="?", const="handmade", choices=test_set_names, metavar="NAME",
                        help="also draw a shipped test set: handmade (the default), broad or hard")
    render.add_argument("--encodings", help="a JSON file of terrains to draw")
    render.add_argument("--out", required=True, help="PNG file to write")
    render.set_defaults(handler=cmd_terrain_render)
    sample = terrain.add_parser("sample", help="draw a broad test set: encodings from the broad test distribution")
    sample.add_argument("--count", type=int, default=60, help="terrains to draw (default 60)")
    sample.add_argument("--seed", type=int, required=True, help="the draw's seed")
    sample.add_argument("--first-terrain-seed", type=int, default=200, help="terrain seed of the first terrain")
    sample.add_argument("--out", required=True, help="JSON file to write (never overwritten)")
    sample.set_defaults(handler=cmd_terrain_sample)

    rollout = commands.add_parser("rollout", help="run one zero-action episode (trajectory generators alone)")
    rollout.add_argument("--encoding", default="0,0,0,0,0,0,0,0", help="8 comma-separated values in [0,1]")
    rollout.add_argument("--seed", type=int, default=0, help="episode and terrain seed")
    rollout.add_argument("--reward", default="thesis", choices=["thesis", "energy"])
    rollout.add_argument("--frames", help="write PNG frames to this folder")
    rollout.add_argument("--json", action="store_true", help="print one JSON object")
    rollout.set_defaults(handler=cmd_rollout)

    pretrain = commands.add_parser("pretrain", help="train the flat-ground policy with ARS from zero parameters")
    pretrain.add_argument("--out", required=True, help="run directory (never overwritten without --resume)")
    pretrain.add_argument("--iterations", type=int, help="total ARS iterations (default from the config)")
    pretrain.add_argument("--workers", type=int, help="rollout workers (default: one per core)")
    pretrain.add_argument("--seed", type=int, help="run seed (default 0)")
    pretrain.add_argument("--address", help="join a Ray cluster at HOST:PORT instead of starting Ray here")
    pretrain.add_argument("--resume", action="store_true", help="continue the run in --out where it stopped")
    pretrain.add_argument("--config", help="JSON file overriding PretrainConfig fields")
    pretrain.add_argument("--init", metavar="POLICY",
                          help="start from this policy file instead of zero parameters (a second training phase)")
    pretrain.add_argument("--local", action="store_true", help="run rollouts in this process, without Ray")
    pretrain.add_argument("--no-progress", action="store_true", help="no progress bar")
    pretrain.set_defaults(handler=cmd_pretrain)

    run = commands.add_parser("run", help="run a curriculum (an outer loop of the thesis) from the pre-trained policy")
    run.add_argument("algorithm", nargs="?", help="a curriculum: specialists, generalist, open-poet, close-poet, "
                     "open-generalist; a baseline: random, levels, ramp; or a teacher: alp-gmm, adr, "
                     "plr, accel, sfl (see --list)")
    run.add_argument("--out", help="run directory (never overwritten without --resume)")
    run.add_argument("--budget", default="quick", help="smoke, quick, medium, long or thesis (see --list)")
    run.add_argument("--config", help="JSON file overriding the budget's settings (docs/curricula.md)")
    run.add_argument("--seed", type=int, help="run seed (default 0)")
    run.add_argument("--workers", type=int, help="rollout workers (default: one per core)")
    run.add_argument("--address", help="join a Ray cluster at HOST:PORT instead of starting Ray here")
    run.add_argument("--init", metavar="POLICY", help="start from this policy file (default: the shipped pre-trained one)")
    run.add_argument("--resume", action="store_true", help="continue the run in --out where it stopped")
    run.add_argument("--target", metavar="ENC", help="ramp only: the target terrain, 8 comma-separated values in [0,1]")
    run.add_argument("--list", action="store_true", help="list the algorithms and budgets")
    run.add_argument("--local", action="store_true", help="run rollouts in this process, without Ray")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.set_defaults(handler=cmd_run)

    sweep = commands.add_parser("sweep", help="run every (algorithm, seed) of a grid, one run directory each, resumable")
    sweep.add_argument("--algorithms", required=True, help="comma-separated algorithms (poet run --list)")
    sweep.add_argument("--seeds", default="0", help="run seeds: a range like 0-4 or a list like 0,1,5")
    sweep.add_argument("--budget", default="quick", help="smoke, quick, medium, long or thesis (see poet run --list)")
    sweep.add_argument("--out", required=True, help="sweep directory (never overwritten without --resume)")
    sweep.add_argument("--config", help="JSON: curriculum keys for all, and per-algorithm sections (docs/workflow.md)")
    sweep.add_argument("--workers", type=int, help="rollout workers (default: one per core; on a cluster, per run)")
    sweep.add_argument("--address", help="join a Ray cluster at HOST:PORT and run the runs side by side")
    sweep.add_argument("--resume", action="store_true", help="finish the sweep in --out (finished runs are skipped)")
    sweep.add_argument("--local", action="store_true", help="run rollouts in this process, without Ray")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bars")
    sweep.set_defaults(handler=cmd_sweep)

    status = commands.add_parser("status", help="where a sweep or a run stands: each run's steps, loop time, "
                                 "last test, and the loop time left (reads only)")
    status.add_argument("dir", help="a sweep directory (poet sweep --out) or a run directory")
    status.set_defaults(handler=cmd_status)

    evaluate = commands.add_parser("evaluate", help="run a policy file's episodes without learning")
    evaluate.add_argument("--policy", required=True, help="a policy .npz file")
    evaluate.add_argument("--encoding", help="8 comma-separated values in [0,1] (default flat)")
    evaluate.add_argument("--encodings", help="a JSON file of terrains")
    evaluate.add_argument("--test-set", nargs="?", const="handmade", choices=test_set_names, metavar="NAME",
                          help="a shipped held-out test set: handmade (the default), broad or hard")
    evaluate.add_argument("--episodes", type=int, default=10, help="episodes per terrain")
    evaluate.add_argument("--seed", type=int, default=0, help="first episode seed (and terrain seed for --encoding)")
    evaluate.add_argument("--pushes", action="store_true", help="random N(0, 30 N) pushes at every action")
    evaluate.add_argument("--push-force", type=float, help="one sideways (+y) push of this many newtons ...")
    evaluate.add_argument("--push-time", type=float, help="... for one physics step at this time (s)")
    evaluate.add_argument("--friction", type=float, help="fixed foot friction (default U(0.4, 0.8) per episode)")
    evaluate.add_argument("--terrain-seeds", type=int, default=1, metavar="K",
                          help="run each terrain on its terrain seed and the K-1 after it (default 1)")
    evaluate.add_argument("--heading-gain", type=float,
                          help="the heading loop's gain (1/s; default envs.commands.HEADING_GAIN; 0 = off)")
    evaluate.add_argument("--yaw-rate", type=float,
                          help="a constant yaw-rate command (rad/s, + = left) with the heading loop off")
    evaluate.add_argument("--frames", help="write PNG frames of every episode under this folder")
    evaluate.add_argument("--json", action="store_true", help="print one JSON object")
    evaluate.set_defaults(handler=cmd_evaluate)

    policy = commands.add_parser("policy", help="policy files").add_subparsers(
        dest="policy_command", required=True, metavar="SUBCOMMAND"
    )
    migrate = policy.add_parser("migrate", help="turn a policy of an old observation layout (v1, v2) into today's (v3)")
    migrate.add_argument("policy", help="a policy .npz file of layout a1-pmtg-obs-v1 or a1-pmtg-obs-v2")
    migrate.add_argument("--out", required=True, help="the new policy file (must not exist)")
    migrate.set_defaults(handler=cmd_policy_migrate)

    plot = commands.add_parser("plot", help="plots of run outputs").add_subparsers(
        dest="plot_command", required=True, metavar="SUBCOMMAND"
    )
    plot_pretrain = plot.add_parser("pretrain", help="learning curve of a pre-training run")
    plot_pretrain.add_argument("--metrics", required=True, nargs="+", metavar="CSV[:N]",
                               help="a run's metrics.csv, or the phases of a training in order, each but the last "
                                    "as PATH:N (N = iterations of the policy the next phase started from)")
    plot_pretrain.add_argument("--write-csv", help="also write the (chained) metrics to this CSV")
    plot_pretrain.add_argument("--out", required=True, help="PNG file to write")
    plot_pretrain.add_argument("--window", type=int, default=10, help="rolling-mean window (iterations)")
    plot_pretrain.set_defaults(handler=cmd_plot_pretrain)

    compare = plot.add_parser("compare", help="test-set curves of runs and sweeps: IQM over seeds x terrains and "
                              "its 95%% stratified bootstrap interval per algorithm")
    compare.add_argument("dirs", nargs="+", metavar="DIR", help="run or sweep directories, or folders of runs")
    compare.add_argument("--out", required=True, help="PNG file to write")
    compare.add_argument("--x", default="env_steps", choices=["env_steps", "update_steps", "iteration", "wall_time"],
                         help="x axis: charged env steps (default), the charged steps that went into ARS updates, "
                              "iteration or loop time")
    compare.add_argument("--metric", default="distance", help="reward, distance, success or falls")
    compare.add_argument("--test-set", default="handmade", choices=run_test_set_names,
                         help="the test set the curves are on (default handmade)")
    compare.add_argument("--reps", type=int, default=500, help="bootstrap replicates of the bands (default 500)")
    compare.add_argument("--per-terrain", action="store_true", help="one panel per test terrain")
    compare.add_argument("--past-budget", action="store_true", help="also the tests after each run's budget (runs "
                         "made before issue 20 have no test at it; named in the title)")
    compare.add_argument("--log-x", action="store_true",
                         help="symmetric-log x axis (a long run beside short ones); x = 0 stays in view")
    compare.add_argument("--csv", help="also write the aggregated table here")
    compare.add_argument("--exclude-terrain", action="append", default=[], metavar="NAME",
                         help="leave this test terrain out (repeatable)")
    compare.set_defaults(handler=cmd_plot_compare)

    stats = commands.add_parser("compare", help="algorithms at equal charged env steps: IQM, probability of "
                                "improvement and performance profiles with 95%% stratified bootstrap intervals")
    stats.add_argument("dirs", nargs="+", metavar="DIR", help="run or sweep directories, or folders of runs")
    stats.add_argument("--metric", default="distance", help="distance, success or falls (default distance)")
    stats.add_argument("--test-set", choices=tuple(TEST_SETS),
                       help="one test set (default: every one all the runs were tested on); hard only with --final "
                       "(the runs do not test on it while they train; poet final-test does)")
    stats.add_argument("--at-steps", type=int, help="charged env steps to compare at: each run's last test at or "
                       "before them (default: the smallest budget among the runs)")
    stats.add_argument("--reference", help="the algorithm the others are compared with (default random)")
    stats.add_argument("--across-inits", action="store_true", help="compare runs from different init policies, "
                       "each algorithm labelled with its init policy's file name (the question of one init "
                       "against another)")
    stats.add_argument("--types", help="only the test terrains made of these terrain types alone, e.g. "
                       "steps,stairs (one or more of them, no other type)")
    stats.add_argument("--per-terrain", action="store_true", help="also each terrain alone: every algorithm's "
                       "mean over runs and P(better than the reference) there (with --csv, FILE_per_terrain.csv)")
    stats.add_argument("--final", action="store_true", help="score each run by its final_test.csv (its agents at "
                       "the budget on many test episodes: poet final-test) instead of its own tests")
    stats.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
    stats.add_argument("--reps", type=int, default=10_000, help="bootstrap replicates of the IQM (default 10000; "
                       "the probability of improvement and the profiles take 2000)")
    stats.add_argument("--out", help="PNG file of the interval estimates (beside it *_profile.png)")
    stats.add_argument("--csv", help="write the table here")
    stats.set_defaults(handler=cmd_compare)

    final = commands.add_parser("final-test", help="score runs' agents at their budget on many test episodes, "
                                "into final_test.csv (for poet compare --final)")
    final.add_argument("dirs", nargs="+", metavar="DIR", help="run or sweep directories, or folders of runs")
    final.add_argument("--terrain-seeds", type=int, default=8, help="terrain seeds per hand-made terrain (default 8)")
    final.add_argument("--broad-terrain-seeds", type=int, default=2,
                       help="terrain seeds per broad terrain (default 2)")
    final.add_argument("--hard-terrain-seeds", type=int, default=3,
                       help="terrain seeds per terrain of the hard set (default 3; 0 leaves the hard set out)")
    final.add_argument("--episodes", type=int, default=2, help="episodes per terrain seed (default 2)")
    final.add_argument("--workers", type=int, help="rollout workers (default: one per core)")
    final.add_argument("--address", help="join a Ray cluster at HOST:PORT")
    final.add_argument("--local", action="store_true", help="run rollouts in this process, without Ray")
    final.set_defaults(handler=cmd_final_test)

    plot_archive = plot.add_parser("archive", help="how a run's terrain archive spread over the encoding space")
    plot_archive.add_argument("run", help="a run directory")
    plot_archive.add_argument("--out", required=True, help="PNG file to write")
    plot_archive.set_defaults(handler=cmd_plot_archive)

    archive = commands.add_parser("archive", help="a run's terrain archive: table, gallery, lineage")
    archive.add_argument("run", help="a run directory")
    archive.add_argument("--sort", default="created", help="novelty, created or score")
    archive.add_argument("--status", help="only active or retired envs")
    archive.add_argument("--csv", help="also write the table here")
    archive.add_argument("--render", metavar="FILE.png", help="draw the envs' terrains into a gallery instead")
    archive.add_argument("--top", type=int, help="with --render: only the first N of the sorted table")
    archive.add_argument("--lineage", type=int, metavar="ENV", help="the env's ancestors back to the first env")
    archive.add_argument("--by-type", action="store_true",
                         help="what the run trained on: entries per dominant type and each type's mean height")
    archive.set_defaults(handler=cmd_archive)

    robustness = commands.add_parser("robustness", help="survival and distance of policies against pushes, payload, "
                                     "friction and terrain roughness")
    robustness.add_argument("--policy", required=True, action="append", metavar="FILE", help="a policy .npz (repeat)")
    robustness.add_argument("--out", required=True, help="a new directory for the CSVs and plots")
    robustness.add_argument("--tests", default="push,payload,friction,roughness", help="which tests, comma-separated")
    robustness.add_argument("--levels", action="append", metavar="TEST=v1,v2,...", help="levels of one test")
    robustness.add_argument("--episodes", type=int, default=10, help="episodes per (policy, test, level)")
    robustness.add_argument("--seed", type=int, default=0, help="seed of the episodes, push times and directions")
    robustness.add_argument("--workers", type=int, help="rollout workers (default: one per core)")
    robustness.add_argument("--address", help="join a Ray cluster at HOST:PORT instead of starting Ray here")
    robustness.add_argument("--local", action="store_true", help="run episodes in this process, without Ray")
    robustness.set_defaults(handler=cmd_robustness)

    render = commands.add_parser("render", help="an animated GIF of one rollout, the camera following the robot")
    render.add_argument("--policy", required=True, help="a policy .npz file")
    render.add_argument("--encoding", default="0,0,0,0,0,0,0,0", help="8 comma-separated values in [0,1]")
    render.add_argument("--out", required=True, help="GIF file to write")
    render.add_argument("--seed", type=int, default=0, help="episode seed")
    render.add_argument("--terrain-seed", type=int, default=0, help="terrain seed")
    render.add_argument("--fps", type=int, default=15, help="frames per second of the GIF (at most 60)")
    render.add_argument("--width", type=int, default=240, help="frame width in pixels (height is 3/4 of it)")
    render.add_argument("--seconds", type=float, default=7.0, help="how much of the 7-s episode to show")
    render.set_defaults(handler=cmd_render)

    bench = commands.add_parser("bench", help="benchmarks").add_subparsers(
        dest="bench_command", required=True, metavar="SUBCOMMAND"
    )
    bench_env = bench.add_parser("env", help="simulation speed against bare physics")
    bench_env.add_argument("--steps", type=int, default=1200)
    bench_env.add_argument("--rounds", type=int, default=5)
    bench_env.add_argument("--json", action="store_true")
    bench_env.set_defaults(handler=cmd_bench_env)
    bench_ars = bench.add_parser("ars", help="ARS iteration time with 1 and 2 Ray workers and in-process")
    bench_ars.add_argument("--directions", type=int, default=32)
    bench_ars.add_argument("--seed", type=int, default=0)
    bench_ars.add_argument("--rounds", type=int, default=1, help="repeat the timings, report medians")
    bench_ars.add_argument("--bare-episodes", type=int, default=24,
                           help="episodes for the machine's own two-process scaling (no Ray)")
    bench_ars.add_argument("--json", action="store_true")
    bench_ars.set_defaults(handler=cmd_bench_ars)
    bench_policy = bench.add_parser(
        "policy", help="a policy file on flat ground: walking, random pushes, the 4000 N strong push, against the goals"
    )
    bench_policy.add_argument("--policy", nargs="+", default=None, metavar="FILE",
                              help="policy .npz files (default: the shipped pre-trained one); several: one line each")
    bench_policy.add_argument("--episodes", type=int, default=10, help="episodes (seeds) per condition")
    bench_policy.add_argument("--seed", type=int, default=0, help="first episode seed")
    bench_policy.add_argument("--heading-gain", type=float, help="the heading loop's gain (1/s; default "
                              "envs.commands.HEADING_GAIN)")
    bench_policy.add_argument("--json", action="store_true")
    bench_policy.set_defaults(handler=cmd_bench_policy)
    bench_curriculum = bench.add_parser("curriculum", help="one open-poet iteration: worker time in episodes and terrain changes")
    bench_curriculum.add_argument("--pairs", type=int, default=8)
    bench_curriculum.add_argument("--workers", type=int, help="rollout workers (default: one per core)")
    bench_curriculum.add_argument("--seed", type=int, default=0)
    bench_curriculum.add_argument("--json", action="store_true")
    bench_curriculum.set_defaults(handler=cmd_bench_curriculum)
    bench_grid = bench.add_parser("grid", help="a policy on every grid cell: the curricula's score, distance, falls")
    bench_grid.add_argument("--policy", help="a policy .npz file (default: the shipped pre-trained one)")
    bench_grid.add_argument("--grid", help="a grid file (default runs/grid.json)")
    bench_grid.add_argument("--config", help="curriculum config keys that change the score (e.g. the reward)")
    bench_grid.add_argument("--episodes", type=int, default=4, help="episodes per cell (one per terrain seed)")
    bench_grid.add_argument("--workers", type=int, help="rollout workers (default: one per core)")
    bench_grid.add_argument("--seed", type=int, default=0)
    bench_grid.add_argument("--json", action="store_true")
    bench_grid.set_defaults(handler=cmd_bench_grid)
    bench_gait = bench.add_parser("gait", help="a policy's gait on flat ground in numbers: base rocking, foot lift")
    bench_gait.add_argument("--policy", default=None, help="a policy .npz file (default: the shipped pre-trained one)")
    bench_gait.add_argument("--episodes", type=int, default=5)
    bench_gait.add_argument("--seed", type=int, default=0, help="first episode seed")
    bench_gait.add_argument("--json", action="store_true")
    bench_gait.set_defaults(handler=cmd_bench_gait)
    return parser


def main(argv=None) -> int:
    if argv is None:  # the command itself, not a call from Python: glibc's maths pinned for the run (envs.libm)
        from envs import libm

        libm.pin_by_reexec()
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.handler(args)
        sys.stdout.flush()  # here, so that a reader gone away is caught below, not at the interpreter's exit
        return code
    except BrokenPipeError:  # the reader went away (`poet archive RUN | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except (UserError, ValueError, KeyboardInterrupt) as error:
        if isinstance(error, KeyboardInterrupt):
            print("poet: interrupted", file=sys.stderr)
            return 130
        print(f"poet: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
