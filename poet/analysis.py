"""Reading run and sweep directories with pandas: test-set curves, their mean and spread over seeds, archives.

A run directory (``poet run``) holds ``run.json``, ``metrics.csv``,
``test.csv``, ``archive.csv`` and ``agents/``; a sweep directory (``poet
sweep``) holds ``sweep.json`` and run directories.  Nothing here writes to
either.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from poet.curricula.engine.heldout import answers
from poet.curricula.parts.level_scores import SUCCESS_DISTANCE_M  # a test episode's success, as the teachers'

X_AXES = {"env_steps": "env steps (charged)", "update_steps": "env steps in ARS updates",
          "iteration": "iteration", "wall_time": "wall time (s)"}
METRICS = {"reward": "test reward per episode", "distance": "test distance (m in 7 s)",
           "falls": "test falls (fraction of episodes)", "success": "test success (fraction of episodes)"}
# Per (iteration, terrain) one agent answers for a population (``answers``: chosen on held-out terrain seeds).
_VALUE_COLUMNS = {"reward": "reward", "distance": "distance_m", "falls": "fell", "success": "success"}


def success(distance_m, fell):
    """1.0 for an episode that did not fall and walked at least ``SUCCESS_DISTANCE_M``, else 0.0 (arrays too)."""
    return ((np.asarray(fell) == 0) & (np.asarray(distance_m, dtype=np.float64) >= SUCCESS_DISTANCE_M)).astype(np.float64)


class AnalysisError(ValueError):
    """Input that cannot be analysed; the message is one line."""


def _has_a_test(run: Path) -> bool:
    """A run (``run.json``) whose ``test.csv`` has a row under its header."""
    if not (run / "run.json").is_file():
        return False
    try:
        with open(run / "test.csv") as stream:
            return bool(stream.readline()) and bool(stream.readline())
    except OSError:
        return False


def find_runs(paths) -> list[Path]:
    """Run directories in ``paths``: each a run (``run.json``), a sweep (``sweep.json``, its runs) or a folder
    whose subfolders are runs (one algorithm's seeds in a sweep)."""
    runs: list[Path] = []
    for path in map(Path, paths):
        if (path / "run.json").is_file():
            runs.append(path)
        elif (path / "sweep.json").is_file():
            try:
                sweep = json.loads((path / "sweep.json").read_text())
                listed = [path / run["path"] for run in sweep["runs"]]
            except (json.JSONDecodeError, KeyError, TypeError) as error:
                raise AnalysisError(f"{path / 'sweep.json'} is unreadable ({error})") from None
            runs.extend(run for run in listed if _has_a_test(run))  # not started or no test yet: nothing to draw
        elif path.is_dir() and (inner := sorted(p for p in path.iterdir() if (p / "run.json").is_file())):
            runs.extend(run for run in inner if _has_a_test(run))  # a folder of runs: one algorithm's seeds
        else:
            raise AnalysisError(f"{path} is neither a run directory (run.json), a sweep (sweep.json) "
                                "nor a folder of runs")
    if not runs:
        raise AnalysisError("no run has started in the given directories")
    return runs


def read_run(run_dir, *, test_file: str = "test.csv") -> dict:
    """``{"path", "algorithm", "seed", "budget", "config", "info", "finished", "test", "metrics"}`` of one run
    (``info``: its run.json; ``test`` and ``metrics``: DataFrames; ``test`` read from ``test_file``, which
    ``final_test.csv`` replaces for the final agents' scores, ``poet.final_test``)."""
    import pandas as pd

    from poet.rundir import run_status

    run_dir = Path(run_dir)
    try:
        info = json.loads((run_dir / "run.json").read_text())
        if not (run_dir / test_file).is_file() and test_file != "test.csv":
            raise AnalysisError(f"{run_dir} has no {test_file}: score it first with poet final-test {run_dir}")
        test = pd.read_csv(run_dir / test_file)
        metrics = pd.read_csv(run_dir / "metrics.csv")
    except (OSError, json.JSONDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise AnalysisError(f"{run_dir} is not a readable run ({error})") from None
    if test.empty:
        raise AnalysisError(f"{run_dir} has no test-set row yet")
    if "test_set" not in test:  # written before issue 20: the hand-made set only, no budget test
        test["test_set"], test["at_budget"] = "handmade", 0
    test["success"] = success(test["distance_m"], test["fell"])
    finished = run_status(run_dir)["status"] == "finished"  # without a checkpoint: by metrics.csv's last row
    return {"path": run_dir, "algorithm": info.get("algorithm", "?"), "seed": info.get("seed"),
            "budget": info.get("budget"), "config": _settings(info.get("config", {}), info.get("algorithm")), "info": info,
            "finished": finished, "test": test, "metrics": metrics}


def _settings(config: dict, algorithm) -> dict:
    """A stored config as one flat dict: the engine's keys and the run's own section's keys side by side (as
    runs from before the sections stored them), other algorithms' sections left out."""
    from poet.curricula.interface.registry import teachers

    TEACHERS = teachers()

    config = config or {}
    own = config.get(algorithm, {}) if isinstance(config.get(algorithm), dict) else {}
    return {**_flat({k: v for k, v in config.items() if k not in TEACHERS}), **own}


def _flat(config, prefix: str = "") -> dict:
    """``{"ars": {"noise": 0.01}}`` -> ``{"ars.noise": 0.01}``."""
    out = {}
    for key, value in (config or {}).items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def label_runs(runs: list[dict]) -> list[str]:
    """A curve label per run: its algorithm, plus the config keys (and the budget) in which runs of that
    algorithm differ, so variants of one algorithm are drawn apart and seeds of one variant together."""
    # A key at its budget's value is no variant of its own: runs of two budgets differ in it through the budget.
    presets = {(run["budget"], run["algorithm"]): _budget_preset(run["budget"], run["algorithm"]) for run in runs}
    settings = [{k: (None if k in (preset := presets[run["budget"], run["algorithm"]]) and preset[k] == v else v)
                 for k, v in run["config"].items()} for run in runs]
    labels = []
    for run in runs:
        same = [s for r, s in zip(runs, settings) if r["algorithm"] == run["algorithm"]]
        # A key that an older run lacks (added to the config since) does not tell variants apart.
        keys = sorted({k for s in same for k in s if any(k in o and o[k] != s[k] for o in same)} - {"seed"})
        budgets = {r["budget"] for r in runs if r["algorithm"] == run["algorithm"]}
        parts = [f"{k.split('.')[-1] if k.count('.') else k}={run['config'].get(k)}" for k in keys]
        if len(budgets) > 1:
            parts.insert(0, f"budget={run['budget']}")
        labels.append(run["algorithm"] + (f" ({', '.join(parts)})" if parts else ""))
    return labels


def _budget_preset(name, algorithm) -> dict:
    """The flat config of budget ``name`` for ``algorithm``, or {} for a name this version does not know."""
    from poet.config import to_dict
    from poet.curricula.engine.run_config import BUDGETS, resolve, stored_config

    if name not in BUDGETS:
        return {}
    config, settings = resolve(name)
    if algorithm not in settings:  # an algorithm this version does not know: the engine's settings only
        return _flat(to_dict(config))
    return _settings(stored_config(config, algorithm, settings[algorithm]), algorithm)


def test_curve(run: dict, *, metric: str = "distance", per_terrain: bool = False, exclude_terrains=(),
               test_set: str = "handmade", within_budget: bool = True):
    """One run's test score at every test: a DataFrame with iteration, env_steps, update_steps, wall_time,
    value (and terrain when ``per_terrain``).  ``update_steps``: the charged steps that went into ARS updates
    so far (``metrics.csv``'s ``steps_optimisation``; NaN for runs without that column), for telling how
    much a curriculum's levels teach per update from how many steps it spends choosing them.

    Per (test, terrain) the run's answer (``answers``: a generalist's own
    score; a population's agent chosen on held-out terrain seeds); without
    ``per_terrain`` the value is the mean over terrains (falls: the fraction
    of the answering episodes that fell).  Only the terrains of ``test_set``
    that every test of the run has (the periodic tests take part of the broad
    set, the budget test all of it).  ``within_budget``: tests after the
    run's budget (the one that ends its last iteration) left out, so that
    runs compare at equal charged steps.  ``exclude_terrains``: test
    terrains left out (for example the plain stairs, whose second terrain
    seed is a copy of the first in runs with shared test episode seeds).
    """
    if metric not in METRICS:
        raise AnalysisError(f"unknown metric {metric!r}; choose from {', '.join(METRICS)}")
    test = run["test"][run["test"]["test_set"] == test_set]
    if test.empty:
        raise AnalysisError(f"{run['path']} has no test on the {test_set} test set")
    budget = run["config"].get("budget_env_steps")
    if within_budget and budget:
        test = test[test["env_steps"] <= int(budget)]
    per_test = test.groupby("iteration")["terrain"].agg(lambda names: frozenset(names))
    test = test[test["terrain"].isin(frozenset.intersection(*per_test))]
    unknown = sorted(set(exclude_terrains) - set(test["terrain"]))
    if unknown:
        raise AnalysisError(f"{run['path']}: no test terrain named {', '.join(unknown)} "
                            f"(its test set has {', '.join(dict.fromkeys(test['terrain']))})")
    if set(test["terrain"]) <= set(exclude_terrains):
        raise AnalysisError(f"{run['path']}: every test terrain is excluded")
    best = answers(test[~test["terrain"].isin(list(exclude_terrains))])
    column = _VALUE_COLUMNS[metric]
    if per_terrain:
        curve = best[["iteration", "env_steps", "terrain", column]].rename(columns={column: "value"})
    else:
        curve = best.groupby(["iteration", "env_steps"], sort=True)[column].mean().reset_index().rename(
            columns={column: "value"})
    # The test after iteration i is written with metrics row i - 1 (the test at iteration 0 comes first).
    metrics = run["metrics"]

    def at_tests(column):
        by_test = dict(zip(metrics["iteration"] + 1, metrics[column]))
        return [0.0 if i == 0 else float(by_test.get(i, np.nan)) for i in curve["iteration"]]

    curve["wall_time"] = at_tests("wall_time_s")
    curve["update_steps"] = at_tests("steps_optimisation") if "steps_optimisation" in metrics else np.nan
    return curve.sort_values("iteration").reset_index(drop=True)


# Bootstrap replicates for the bands of ``aggregate`` (one replicate draws an IQM at every grid point).
BAND_REPS = 500


def aggregate(curves: list, *, x: str = "env_steps", points: int = 30, reps: int = BAND_REPS, seed: int = 0):
    """The interquartile mean over seeds and terrains of per-terrain curves on a common x grid, with 95%
    stratified bootstrap intervals (``poet.compare``).

    ``curves``: one DataFrame per run with x, terrain and value (``test_curve``
    with ``per_terrain``).  Each (run, terrain) curve is interpolated linearly
    between its own tests and never extrapolated: at a grid point only the
    seeds that got that far count (column ``n``); the interval (``low``,
    ``high``) is given where all of them count, as one bootstrap over the
    runs within each terrain.  Returns a DataFrame with x, iqm, low, high,
    mean, n.
    """
    import pandas as pd
    from scipy.stats import trim_mean

    from poet.compare import bootstrap, iqm_per_point

    if x not in X_AXES:
        raise AnalysisError(f"unknown x axis {x!r}; choose from {', '.join(X_AXES)}")
    terrains = sorted(set.intersection(*[set(c["terrain"]) for c in curves]))
    runs = []
    for curve in curves:
        series = []
        for terrain in terrains:
            own = curve[curve["terrain"] == terrain]
            xs, ys = own[x].to_numpy(dtype=float), own["value"].to_numpy(dtype=float)
            keep = ~np.isnan(xs)
            series.append((xs[keep], ys[keep]))
        runs.append(series)
    end = max(xs.max() for series in runs for xs, _ in series if len(xs))
    # Iterations are where the tests were; env steps and time differ between seeds, so add an even grid.
    extra = [] if x == "iteration" else [np.linspace(0.0, end, points)]
    tested = [xs for series in runs for xs, _ in series[:1]]
    grid = np.unique(np.concatenate(extra + tested))
    values = np.full((len(runs), len(terrains), len(grid)), np.nan)
    for r, series in enumerate(runs):
        for t, (xs, ys) in enumerate(series):
            inside = (grid >= xs.min()) & (grid <= xs.max()) if len(xs) else np.zeros(len(grid), dtype=bool)
            values[r, t, inside] = np.interp(grid[inside], xs, ys)
    counted = ~np.isnan(values).any(axis=1)  # (runs, points): the run covers the point on every terrain
    n = counted.sum(axis=0)
    full = n == len(runs)
    low = np.full(len(grid), np.nan)
    high = np.full(len(grid), np.nan)
    if full.any():
        _, intervals = bootstrap({"curve": values[:, :, full]}, iqm_per_point, reps=reps, seed=seed)
        low[full], high[full] = intervals["curve"]
    rows = []
    for p, point in enumerate(grid):
        if n[p]:
            own = values[counted[:, p], :, p]
            rows.append({x: point, "iqm": float(trim_mean(own, 0.25, axis=None)), "low": low[p], "high": high[p],
                         "mean": float(own.mean()), "n": int(n[p])})
    return pd.DataFrame(rows)


def compare_table(run_dirs, *, metric: str = "distance", x: str = "env_steps", per_terrain: bool = False,
                  exclude_terrains=(), test_set: str = "handmade", reps: int = BAND_REPS, past_budget: bool = False):
    """Every algorithm's aggregated test curve: (table with algorithm[, terrain], x, iqm, low, high, mean, n;
    run summaries).

    ``algorithm`` is the curve's label: the algorithm's name, with the config
    keys its runs differ in when one algorithm comes in several variants.
    ``past_budget``: keep each run's tests after its budget (for runs made
    before issue 20, which have no test at it).
    """
    import pandas as pd

    runs = [read_run(path) for path in run_dirs]
    for run, label in zip(runs, label_runs(runs)):
        run["label"] = label
    frames = []
    for algorithm in dict.fromkeys(run["label"] for run in runs):
        own = [run for run in runs if run["label"] == algorithm]
        for run in own:
            if x == "update_steps" and "steps_optimisation" not in run["metrics"]:
                raise AnalysisError(f"{run['path']}: its metrics.csv has no steps_optimisation column to plot "
                                    "against update_steps")
        curves = [test_curve(run, metric=metric, per_terrain=True, exclude_terrains=exclude_terrains,
                             test_set=test_set, within_budget=not past_budget) for run in own]
        if per_terrain:
            for terrain in dict.fromkeys(curves[0]["terrain"]):
                table = aggregate([c[c["terrain"] == terrain] for c in curves], x=x, reps=reps)
                frames.append(table.assign(algorithm=algorithm, terrain=terrain))
        else:
            frames.append(aggregate(curves, x=x, reps=reps).assign(algorithm=algorithm))
    table = pd.concat(frames, ignore_index=True)
    leading = ["algorithm", "terrain"] if per_terrain else ["algorithm"]
    summaries = [{"algorithm": run["label"], "seed": run["seed"], "finished": run["finished"],
                  "path": str(run["path"])} for run in runs]
    return table[leading + [x, "iqm", "low", "high", "mean", "n"]], summaries


# ---------------------------------------------------------------- the archive
ARCHIVE_SORTS = {"novelty": ("novelty", False), "created": ("created", True), "score": ("best_score", False)}


def read_archive(run_dir):
    """A run's ``archive.csv`` as a DataFrame (one row per env ever admitted)."""
    import pandas as pd

    run_dir = Path(run_dir)
    if not (run_dir / "run.json").is_file():
        raise AnalysisError(f"{run_dir} is not a run directory (no run.json)")
    try:
        archive = pd.read_csv(run_dir / "archive.csv")
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise AnalysisError(f"{run_dir} has no readable archive.csv ({error})") from None
    archive["parent"] = archive["parent"].astype("Int64")
    archive["name"] = archive["name"].fillna("")  # open-ended children have no name
    return archive


def _with_status(archive, status):
    if status is None:
        return archive
    if status not in ("active", "retired"):
        raise AnalysisError(f"unknown status {status!r}; choose from active, retired")
    return archive[archive["status"] == status]


def archive_table(archive, *, sort: str = "created", status: str | None = None):
    """The archive with a compact ``encoding`` column, filtered by ``status`` and sorted by ``sort``."""
    from terrains import ENCODING_NAMES

    if sort not in ARCHIVE_SORTS:
        raise AnalysisError(f"unknown sort key {sort!r}; choose from {', '.join(ARCHIVE_SORTS)}")
    table = _with_status(archive, status).copy()
    table["encoding"] = [",".join(f"{v:.2f}" for v in row) for row in table[list(ENCODING_NAMES)].to_numpy()]
    column, ascending = ARCHIVE_SORTS[sort]
    table = table.sort_values([column, "env_id"], ascending=[ascending, True], na_position="last")
    columns = ["env_id", "name", "encoding", "dominant_type", "parent", "created", "novelty", "criterion_score",
               "status", "best_agent", "best_score"]
    return table[columns].reset_index(drop=True)


def archive_by_type(archive, *, status: str | None = None):
    """What a run trained on, by dominant terrain type: one row per type present, then ``all``.

    Columns: ``envs`` (how many archive entries have that dominant type), ``share`` (of all entries) and, for
    each terrain type, the mean of its height parameter over those entries (``mountains`` is
    ``mountains_amplitude``, ``steps`` ``steps_height``, ``hills`` ``hills_amplitude``, ``stairs``
    ``stairs_height``; each in [0, 1]). It counts entries, not the steps spent on them: an open-ended run keeps
    an env for many iterations, domain randomisation draws new ones every iteration.
    """
    import pandas as pd

    from terrains import ENCODING_NAMES, TERRAIN_TYPES

    archive = _with_status(archive, status)
    heights = {kind: ENCODING_NAMES[2 * index] for index, kind in enumerate(TERRAIN_TYPES)}
    groups = [(kind, archive[archive["dominant_type"] == kind]) for kind in ("flat", *TERRAIN_TYPES)]
    rows = []
    for kind, part in [*groups, ("all", archive)]:
        if part.empty:
            continue
        rows.append({"dominant_type": kind, "envs": len(part), "share": len(part) / len(archive),
                     **{kind_: float(part[column].mean()) for kind_, column in heights.items()}})
    return pd.DataFrame(rows, columns=["dominant_type", "envs", "share", *heights])


def lineage(archive, env_id: int) -> list[dict]:
    """The env and its ancestors, oldest last, each as a row dict (stops at an env without a parent)."""
    import pandas as pd

    by_id = {int(row["env_id"]): row for row in archive.to_dict("records")}
    if env_id not in by_id:
        raise AnalysisError(f"env {env_id} is not in the archive (ids {min(by_id)}..{max(by_id)})")
    chain, current = [], env_id
    while current is not None and current in by_id and all(current != row["env_id"] for row in chain):
        row = by_id[current]
        chain.append(row)
        current = None if pd.isna(row["parent"]) else int(row["parent"])
    return chain
