"""Which runs a path names: one folder shape for every command that reads runs.

A path is one of

* a run directory (``run.json``): that run;
* a sweep (``sweep.json``, ``poet sweep --out``): the runs it lists;
* a folder of runs (its seeds): every run below it, the arm named by the folder;
* a folder of arms (each a folder of runs, such as an experiment's ``random/``, ``levels/``, ...): every run
  below it, each arm named by its folder's path below the one given.

A run named directly or through a sweep has no folder of its own to be named by: the analysis labels it by its
algorithm and the settings in which it differs from the others (``poet.analysis.runs.label_runs``).  A label
given with the path (``--label``) names every run below it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

RUN_FILE = "run.json"  # what marks a run directory (poet.records.rundir writes it)
SWEEP_FILE = "sweep.json"  # what poet sweep writes in its folder


class RunFolderError(ValueError):
    """A path that names no run; the message is one line."""


@dataclass(frozen=True)
class FoundRun:
    """A run directory and the name of its arm (None: to be labelled by its algorithm and settings)."""

    path: Path
    arm: str | None = None


def find_run_dirs(paths, *, labels=None) -> list[FoundRun]:
    """The runs that ``paths`` name (the module's docstring), in the order given and, within a folder, by path.
    ``labels``: None, or one label per path that names each of its runs.  A sweep's runs not started yet (no
    ``run.json``) are left out."""
    paths = [Path(path) for path in paths]
    if labels is not None and len(labels) != len(paths):
        raise RunFolderError(f"{len(labels)} label(s) for {len(paths)} path(s): give one --label per path, "
                             "in the same order")
    found = []
    for index, path in enumerate(paths):
        runs = _runs_of(path)
        if labels is not None:
            runs = [FoundRun(run.path, str(labels[index])) for run in runs]
        found += runs
    return found


def _runs_of(path: Path) -> list[FoundRun]:
    if not path.exists():
        raise RunFolderError(f"{path} does not exist")
    if (path / RUN_FILE).is_file():
        return [FoundRun(path)]
    if (path / SWEEP_FILE).is_file():
        try:
            listed = [path / run["path"] for run in json.loads((path / SWEEP_FILE).read_text())["runs"]]
        except (OSError, json.JSONDecodeError, KeyError, TypeError) as error:
            raise RunFolderError(f"{path / SWEEP_FILE} is unreadable ({error})") from None
        return [FoundRun(run) for run in listed if (run / RUN_FILE).is_file()]
    if not path.is_dir():
        raise RunFolderError(f"{path} is a file, not a run directory ({RUN_FILE}), a sweep ({SWEEP_FILE}) or a "
                             "folder of runs")
    runs = sorted(run.parent for run in path.rglob(RUN_FILE))
    if not runs:
        raise RunFolderError(f"{path} holds no run: it is neither a run directory ({RUN_FILE}), a sweep "
                             f"({SWEEP_FILE}), a folder of runs nor a folder of arms")
    runs = [run for run in runs if not any(other in run.parents for other in runs)]  # not a run's own subfolder
    return [FoundRun(run, _arm_name(path, run)) for run in runs]


def _arm_name(given: Path, run: Path) -> str:
    """The arm of ``run`` below ``given``: the folder holding it, by its path below ``given`` (``given``'s own
    name when the runs sit right in it)."""
    holder = run.parent
    if holder == given:
        return given.resolve().name
    return holder.relative_to(given).as_posix()
