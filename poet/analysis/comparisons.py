"""Comparisons of algorithms at equal charged env steps, with interval estimates (Agarwal et al. 2021).

A run's score on one test terrain is its answer there (``poet.records.scores.answers``:
a generalist's own episodes, a population's agent chosen on held-out terrain
seeds), averaged over the terrain's episodes, at the last test taken at or
before ``at_steps`` charged env steps.  An algorithm's scores form a matrix
(runs, terrains).  From it, with ``rliable``:

* the interquartile mean over all (run, terrain) scores, with a 95%
  stratified bootstrap interval (runs resampled within each terrain);
* the probability of improvement of each algorithm over a reference, P(X > Y)
  averaged over terrains (the Mann-Whitney statistic over runs), with its
  interval from the same bootstrap;
* performance profiles: the share of (run, terrain) scores above each
  threshold tau, with intervals.

Every random choice is seeded: the same inputs and ``seed`` give the same
intervals.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from poet.analysis.metrics import COMPARE_METRICS
from poet.analysis.runs import (
    TEST_SET_KEYS,
    AnalysisError,
    listed_terrains,
    read_labelled_runs,
)
from poet.analysis.statistics import IMPROVEMENT_REPS, IQM_REPS, bootstrap, iqm, probability_of_improvement
from poet.records.rundir import FINAL_TEST
from poet.records.scores import answers, settings_of
from terrains import TERRAIN_TYPES, present_types

DEFAULT_REFERENCE = "random"


class CompareError(AnalysisError):
    """Runs that cannot be compared; the message is one line."""


def _fingerprint(document) -> str:
    return hashlib.sha256(json.dumps(document, sort_keys=True).encode()).hexdigest()[:12]


def scores_at(run: dict, *, test_set: str, at_steps: int):
    """One run's per-terrain answer at the last test at or before ``at_steps`` on ``test_set``.

    Returns (DataFrame with terrain, distance_m, fell, success; the test's env steps), kept in the run's dict
    (``answers_at``), since every metric of a comparison asks for the same answers.
    """
    cache = run.setdefault("answers_at", {})
    if (test_set, at_steps) not in cache:
        cache[(test_set, at_steps)] = _scores_at(run, test_set=test_set, at_steps=at_steps)
    table, steps = cache[(test_set, at_steps)]
    return table.copy(), steps


def _scores_at(run: dict, *, test_set: str, at_steps: int):
    test = run["test"]
    test = test[(test["test_set"] == test_set) & (test["env_steps"] <= at_steps)]
    if test.empty:
        raise CompareError(f"{run['path']} has no test on the {test_set} test set at or before {at_steps} env steps")
    iteration = int(test["iteration"].max())
    chosen = test[test["iteration"] == iteration]
    table = answers(chosen)
    return table[["terrain", "distance_m", "fell", "success"]], int(chosen["env_steps"].iloc[0])


def check_same_tests(runs: list[dict], *, test_set: str, across_inits: bool = False) -> None:
    """CompareError unless every run was tested on the same ``test_set`` and started from the same init
    policy (unless ``across_inits``)."""
    first = None
    for run in runs:
        info = run["info"]
        terrains = listed_terrains(run, test_set) if test_set in TEST_SET_KEYS else None
        if terrains is None:
            names = sorted(set(run["test"].loc[run["test"]["test_set"] == test_set, "terrain"]))
            terrains = names or None
        if terrains is None:
            hint = "" if test_set in TEST_SET_KEYS else " (runs are not tested on it while they train: compare " \
                "with --final after poet final-test)"
            raise CompareError(f"{run['path']} has no test on the {test_set} test set{hint}")
        mark = {"test": _fingerprint(terrains), "init": _fingerprint(info.get("init_policy", {}).get("metadata")),
                "init_path": Path(str(info.get("init_policy", {}).get("path", "?"))).name}
        if first is None:
            first = (run, mark)
        elif mark["test"] != first[1]["test"]:
            raise CompareError(f"{run['path']} and {first[0]['path']} were tested on different {test_set} test sets")
        elif mark["init"] != first[1]["init"] and not across_inits:
            raise CompareError(f"{run['path']} and {first[0]['path']} started from different init policies "
                               f"({mark['init_path']} and {first[1]['init_path']})")


def check_comparable(runs: list[dict], *, test_set: str, at_steps: int, across_inits: bool = False) -> None:
    """CompareError unless the runs pass ``check_same_tests`` and each has a budget that reaches ``at_steps``
    (and, if unfinished, has got there); a run scored by its final test at its own budget (``at_own_budget``,
    ``load_comparison``) need not reach it."""
    check_same_tests(runs, test_set=test_set, across_inits=across_inits)
    for run in runs:
        budget = int(run["config"].get("budget_env_steps", 0))
        if budget < at_steps and not run.get("at_own_budget"):
            raise CompareError(f"{run['path']} has a budget of {budget} env steps, which does not reach "
                               f"--at-steps {at_steps}")
        reached = int(run["metrics"]["env_steps"].max()) if not run["metrics"].empty else 0
        if not run["finished"] and reached < at_steps:
            raise CompareError(f"{run['path']} is still running and has reached {reached} of {at_steps} env steps")


def terrains_of_types(runs: list[dict], *, test_set: str, types) -> set[str]:
    """The names of the ``test_set`` terrains (as the first run's ``run.json`` lists them) made of ``types``
    alone: one or more of them and no other type (``terrains.present_types``)."""
    unknown = sorted(set(types) - set(TERRAIN_TYPES))
    if unknown or not types:
        raise CompareError(f"unknown terrain type(s) {unknown}; choose from {', '.join(TERRAIN_TYPES)}")
    terrains = listed_terrains(runs[0], test_set) or []
    names = {t["name"] for t in terrains if set(present_types(t["encoding"])) <= set(types)
             and present_types(t["encoding"])}
    if not names:
        raise CompareError(f"no terrain of the {test_set} test set is made of {'+'.join(types)} alone")
    return names


def score_matrices(runs: list[dict], *, metric: str, test_set: str, at_steps: int, keep: set | None = None):
    """Per label, the scores (runs, terrains) on the terrains every run was tested on (those in ``keep`` if
    given), and the env steps used.

    Returns (``{label: array}``, terrain names, ``{label: [env steps of each run's test]}``).
    """
    column = COMPARE_METRICS[metric][0]
    tables = {}
    for run in runs:
        table, steps = scores_at(run, test_set=test_set, at_steps=at_steps)
        tables.setdefault(run["label"], []).append((table.set_index("terrain")[column], steps))
    common = sorted(set.intersection(*[set(t.index) for own in tables.values() for t, _ in own]))
    if keep is not None:
        common = [name for name in common if name in keep]
    if not common:
        raise CompareError(f"the runs share no terrain of the {test_set} test set"
                           + (" among the chosen types" if keep is not None else ""))
    matrices = {label: np.array([[float(t[name]) for name in common] for t, _ in own]) for label, own in tables.items()}
    steps = {label: [s for _, s in own] for label, own in tables.items()}
    return matrices, common, steps


def update_shares(runs: list[dict], *, at_steps: int) -> dict:
    """``{label: mean over its runs of the share of charged env steps that went into ARS updates}``, at each
    run's last iteration at or before ``at_steps`` (``metrics.csv``'s ``steps_optimisation`` over
    ``env_steps``): what a teacher spends on learning, against choosing levels (scoring, criteria, transfers).
    NaN for a label whose runs' metrics lack the column."""
    shares = {}
    for run in runs:
        metrics = run["metrics"]
        if metrics.empty or "steps_optimisation" not in metrics:
            shares.setdefault(run["label"], []).append(float("nan"))
            continue
        upto = metrics[metrics["env_steps"] <= at_steps]
        last = (upto if not upto.empty else metrics).iloc[-1]
        shares.setdefault(run["label"], []).append(float(last["steps_optimisation"]) / max(float(last["env_steps"]), 1.0))
    return {label: float(np.mean(values)) for label, values in shares.items()}


def _signed(matrices: dict, higher_is_better: bool) -> dict:
    return matrices if higher_is_better else {k: -v for k, v in matrices.items()}


def interval_estimates(matrices: dict, *, reps: int = IQM_REPS, seed: int = 0) -> dict:
    """``{label: (IQM, low, high)}``: the interquartile mean of each (runs, terrains) matrix and its 95%
    stratified bootstrap interval."""
    points, intervals = bootstrap(matrices, lambda x: np.array([iqm(x)]), reps=reps, seed=seed)
    return {k: (float(points[k][0]), float(intervals[k][0][0]), float(intervals[k][1][0])) for k in matrices}


def improvement(matrices: dict, reference: str, *, higher_is_better: bool = True, reps: int = IMPROVEMENT_REPS,
                seed: int = 0) -> dict:
    """``{label: (P(label > reference), low, high)}`` for every label but ``reference``; with
    ``higher_is_better`` False (falls) "better" means lower."""
    signed = _signed(matrices, higher_is_better)
    pairs = {label: (signed[label], signed[reference]) for label in matrices if label != reference}
    if not pairs:
        return {}
    points, intervals = bootstrap(pairs, probability_of_improvement, reps=reps, seed=seed)
    return {k: (float(points[k]), *(float(v) for v in np.ravel(intervals[k]))) for k in pairs}


def performance_profiles(matrices: dict, taus, *, reps: int = IMPROVEMENT_REPS, seed: int = 0) -> dict:
    """``{label: (share above each tau, low, high)}`` over (run, terrain) scores, each an array (len(taus),)."""
    taus = np.asarray(taus, dtype=np.float64)

    def share_above(scores):  # every tau at once: the same counts over the same total as one mean per tau
        scores = np.asarray(scores)
        return (scores[..., None] > taus).mean(axis=tuple(range(scores.ndim)))

    points, intervals = bootstrap(matrices, share_above, reps=reps, seed=seed)
    return {k: (points[k], intervals[k][0], intervals[k][1]) for k in matrices}


def per_terrain(matrices: dict, terrains: list[str], reference: str, *, higher_is_better: bool = True):
    """Where algorithms win and lose: a DataFrame with one row per (terrain, algorithm): the mean over runs, and
    for every algorithm but ``reference`` P(algorithm > reference) on that terrain alone (over pairs of runs,
    no interval: a few runs per terrain cannot carry one)."""
    import pandas as pd

    signed = _signed(matrices, higher_is_better)
    rows = []
    for t, terrain in enumerate(terrains):
        for label, scores in matrices.items():
            row = {"terrain": terrain, "algorithm": label, "runs": len(scores), "mean": float(scores[:, t].mean())}
            if label != reference:
                row["improvement"] = probability_of_improvement(signed[label][:, t:t + 1],
                                                                signed[reference][:, t:t + 1])
            rows.append(row)
    return pd.DataFrame(rows)


def load_comparison(paths, *, at_steps: int | None = None, across_inits: bool = False, final: bool = False,
                    labels=None):
    """The runs under ``paths`` (runs, sweeps, folders of runs or of arms; ``labels``: one per path), labelled
    (``read_labelled_runs``), and the env steps to compare at
    (``at_steps``, by default the smallest budget among them).  ``across_inits``: each label also names the
    run's init policy file, so that one algorithm from two inits compares as two.  ``final``: each run is
    scored by its ``final_test.csv`` (its agents at the budget on many episodes, ``poet.commands.final_tests``);
    without ``at_steps`` each at its own budget, so that runs of two budgets compare as two labels (``label_runs``
    names the budget where an algorithm's runs differ in it)."""
    runs = read_labelled_runs(paths, labels=labels, test_file=FINAL_TEST if final else "test.csv")
    if final:
        first = settings_of(runs[0]["test"])
        for run in runs[1:]:
            other = settings_of(run["test"])
            if other != first:
                raise CompareError(f"{run['path']} and {runs[0]['path']} took their final tests with different "
                                   f"settings ({other} and {first})")
    for run in runs:
        init = Path(str(run["info"].get("init_policy", {}).get("path", "?"))).name
        run["label"] = f"{run['label']} from {init}" if across_inits else run["label"]
    budgets = [int(run["config"].get("budget_env_steps", 0)) for run in runs]
    if at_steps is None and final:  # every run's final test, which lies at or before its own budget
        at_steps = max(budgets)
        for run in runs:
            run["at_own_budget"] = True
    if at_steps is None:
        at_steps = min(budgets)
    if at_steps < 1:
        raise CompareError(f"--at-steps must be positive, got {at_steps}")
    return runs, at_steps


def available_test_sets(runs: list[dict]) -> list[str]:
    """The test sets every run was tested on, hand-made first."""
    return [name for name in ("handmade", "broad", "hard") if all((run["test"]["test_set"] == name).any()
                                                                  for run in runs)]


def compare(runs: list[dict], *, metric: str, test_set: str, at_steps: int, reference: str | None = None,
            seed: int = 0, reps: int = IQM_REPS, improvement_reps: int = IMPROVEMENT_REPS, across_inits: bool = False,
            types=None):
    """The comparison of labelled runs on one test set (its terrains made of ``types`` alone, if given): a
    DataFrame, one row per algorithm, and the matrices.

    Columns: algorithm, runs, terrains, env_steps_min, env_steps_max, iqm, iqm_low, iqm_high, mean,
    update_share (``update_shares``), reference, improvement, improvement_low, improvement_high (empty for
    the reference itself).
    """
    import pandas as pd

    if metric not in COMPARE_METRICS:
        raise CompareError(f"unknown metric {metric!r}; choose from {', '.join(COMPARE_METRICS)}")
    check_comparable(runs, test_set=test_set, at_steps=at_steps, across_inits=across_inits)
    keep = terrains_of_types(runs, test_set=test_set, types=types) if types else None
    matrices, terrains, steps = score_matrices(runs, metric=metric, test_set=test_set, at_steps=at_steps, keep=keep)
    labels = list(matrices)
    if reference is None:
        reference = DEFAULT_REFERENCE if DEFAULT_REFERENCE in labels else labels[0]
    elif reference not in labels:
        raise CompareError(f"unknown reference {reference!r}; the runs hold {', '.join(labels)}")
    higher = COMPARE_METRICS[metric][1]
    iqm = interval_estimates(matrices, reps=reps, seed=seed)
    better = improvement(matrices, reference, higher_is_better=higher, reps=improvement_reps, seed=seed)
    shares = update_shares(runs, at_steps=at_steps)
    rows = []
    for label in labels:
        row = {"algorithm": label, "runs": len(matrices[label]), "terrains": len(terrains),
               "env_steps_min": min(steps[label]), "env_steps_max": max(steps[label]),
               "iqm": iqm[label][0], "iqm_low": iqm[label][1], "iqm_high": iqm[label][2],
               "mean": float(matrices[label].mean()), "update_share": shares.get(label, float("nan")),
               "reference": reference}
        if label in better:
            row.update(improvement=better[label][0], improvement_low=better[label][1],
                       improvement_high=better[label][2])
        rows.append(row)
    table = pd.DataFrame(rows)
    table.insert(0, "test_set", test_set)
    table.insert(1, "metric", metric)
    table.insert(2, "at_steps", at_steps)
    table.insert(3, "types", "+".join(types) if types else "all")
    return table, matrices, terrains
