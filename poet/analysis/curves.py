"""Test-set curves of runs (one per run, per test set and metric) and their IQM and band over seeds.
"""

from __future__ import annotations

import numpy as np

from poet.analysis.metrics import _VALUE_COLUMNS, METRICS, X_AXES
from poet.analysis.runs import AnalysisError, read_labelled_runs
from poet.analysis.statistics import bootstrap, iqm, iqm_per_point
from poet.records.scores import answers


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
    stratified bootstrap intervals (``poet.analysis.statistics``).

    ``curves``: one DataFrame per run with x, terrain and value (``test_curve``
    with ``per_terrain``).  Each (run, terrain) curve is interpolated linearly
    between its own tests and never extrapolated: at a grid point only the
    seeds that got that far count (column ``n``); the interval (``low``,
    ``high``) is given where all of them count, as one bootstrap over the
    runs within each terrain.  Returns a DataFrame with x, iqm, low, high,
    mean, n.
    """
    import pandas as pd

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
            rows.append({x: point, "iqm": iqm(own), "low": low[p], "high": high[p],
                         "mean": float(own.mean()), "n": int(n[p])})
    return pd.DataFrame(rows)


def compare_table(paths, *, labels=None, metric: str = "distance", x: str = "env_steps", per_terrain: bool = False,
                  exclude_terrains=(), test_set: str = "handmade", reps: int = BAND_REPS, past_budget: bool = False):
    """Every arm's aggregated test curve of the runs in ``paths`` (``read_labelled_runs``, ``curve_table``)."""
    runs = read_labelled_runs(paths, labels=labels)
    return curve_table(runs, metric=metric, x=x, per_terrain=per_terrain, exclude_terrains=exclude_terrains,
                       test_set=test_set, reps=reps, past_budget=past_budget)


def curve_table(runs: list[dict], *, metric: str = "distance", x: str = "env_steps", per_terrain: bool = False,
                exclude_terrains=(), test_set: str = "handmade", reps: int = BAND_REPS, past_budget: bool = False):
    """Every algorithm's aggregated test curve of labelled runs (``read_run`` with a ``label``): (table with
    algorithm[, terrain], x, iqm, low, high, mean, n; run summaries).

    ``algorithm`` is the curve's label: the algorithm's name, with the config
    keys its runs differ in when one algorithm comes in several variants
    (``label_runs``).  ``past_budget``: keep each run's tests after its budget
    (for runs made before the budget test existed, which have none at it).
    """
    import pandas as pd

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
