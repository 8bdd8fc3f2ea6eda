"""Reading run and sweep directories with pandas: test-set curves, their mean and spread over seeds, archives.

A run directory (``poet run``) holds ``run.json``, ``metrics.csv``,
``test.csv``, ``archive.csv`` and ``agents/``; a sweep directory (``poet
sweep``) holds ``sweep.json`` and run directories.  Nothing here writes to
either.
"""

from __future__ import annotations

import json
from pathlib import Path

from poet.analysis.metrics import success
from poet.records.config import to_dict
from poet.records.run_folders import FoundRun, RunFolderError, find_run_dirs
from terrains.test_set import named_test_set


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


def find_runs(paths, *, labels=None) -> list[FoundRun]:
    """The runs in ``paths`` that have a test to read, each with its arm's name (``poet.records.run_folders``:
    a run, a sweep, a folder of runs or a folder of arms; ``labels``, one per path, name every run below it)."""
    try:
        found = find_run_dirs(paths, labels=labels)
    except RunFolderError as error:
        raise AnalysisError(str(error)) from None
    given = {Path(path) for path in paths}  # a run named itself is read, to say what it lacks
    runs = [run for run in found if run.path in given or _has_a_test(run.path)]  # no test yet: nothing to draw
    if not runs:
        raise AnalysisError("no run in the given directories has a test yet")
    return runs


def read_labelled_runs(paths, *, labels=None, test_file: str = "test.csv") -> list[dict]:
    """``read_run`` of each run in ``paths`` (``find_runs``), with its ``label``: its arm's name where a folder
    or ``labels`` names it, else its algorithm and the settings in which it differs (``label_runs``)."""
    found = find_runs(paths, labels=labels)
    runs = [read_run(run.path, test_file=test_file) for run in found]
    unnamed = [run for run, where in zip(runs, found) if where.arm is None]
    for run, label in zip(unnamed, label_runs(unnamed)):
        run["label"] = label
    for run, where in zip(runs, found):
        if where.arm is not None:
            run["label"] = where.arm
    return runs


def read_run(run_dir, *, test_file: str = "test.csv") -> dict:
    """``{"path", "algorithm", "seed", "budget", "config", "info", "finished", "test", "metrics"}`` of one run
    (``info``: its run.json; ``test`` and ``metrics``: DataFrames; ``test`` read from ``test_file``, which
    ``final_test.csv`` replaces for the final agents' scores, ``poet.commands.final_tests``)."""
    import pandas as pd

    from poet.records.rundir import run_status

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
    if "test_set" not in test:  # from before the broad set and the budget test: the hand-made set only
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
        parts = [f"{k.split('.')[-1] if k.count('.') else k}={_shown(run['config'].get(k))}" for k in keys]
        if len(budgets) > 1:
            parts.insert(0, f"budget={run['budget']}")
        labels.append(run["algorithm"] + (f" ({', '.join(parts)})" if parts else ""))
    return labels


def _shown(value) -> str:
    """A setting's value in a label; an empty one (a setting left unset, such as no ``region``) as ``none``."""
    return "none" if value in ("", None) else str(value)


def _budget_preset(name, algorithm) -> dict:
    """The flat config of budget ``name`` for ``algorithm``, or {} for a name this version does not know."""
    from poet.curricula.engine.run_config import BUDGETS, resolve, stored_config

    if name not in BUDGETS:
        return {}
    from poet.curricula.interface.registry import teachers

    if algorithm not in teachers():  # an algorithm this version does not know: the engine's settings only
        return _flat(to_dict(resolve(name, algorithms=())[0]))
    config, settings = resolve(name, algorithms=(algorithm,))
    return _settings(stored_config(config, algorithm, settings[algorithm]), algorithm)


# Where run.json lists each test set a run is tested on; the hard set is the package's, scored by poet final-test.
TEST_SET_KEYS = {"handmade": "test_set", "broad": "broad_test_set"}


def listed_terrains(run: dict, test_set: str):
    """The terrains of ``test_set`` the run lists in its run.json, the package's hard set for ``hard``; None
    where neither says (then the names in the run's test rows stand for them)."""
    if test_set in TEST_SET_KEYS:
        return run["info"].get(TEST_SET_KEYS[test_set])
    return named_test_set(test_set)
