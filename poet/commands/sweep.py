"""Experiment sweeps: every (algorithm, seed) of a grid as one ``poet run`` directory, resumable.

A sweep directory holds ``sweep.json`` (what the sweep is) and one run
directory per (algorithm, seed) at ``ALGORITHM/seed_S``.  On one machine the
runs go one after another, each with all the workers, in seed-major order
(every algorithm's seed 0 first), so a half-finished sweep already compares
the algorithms.  On a Ray cluster (``--address``) they go side by side, each
a ``poet run`` subprocess with its share of the cluster's CPUs.

A sweep config is a JSON object: keys of the curriculum config apply to
every algorithm, and a key named after an algorithm holds overrides for that
algorithm only (merged on top), e.g. ``{"test_every": 5, "open-poet":
{"population": 4}}``.  Every merged config is checked before anything starts.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import time
from pathlib import Path

from poet.curricula.engine.loop import CurriculumRun
from poet.curricula.engine.run_config import CurriculumConfig, resolve
from poet.curricula.interface.registry import teacher, teachers
from poet.records.config import layered
from poet.records.run_folders import SWEEP_FILE
from poet.records.rundir import run_progress, run_status

SWEEP_KIND = "poet-sweep"


class SweepError(ValueError):
    """A sweep that cannot start or go on; the message is one line."""


def parse_seeds(text: str) -> list[int]:
    """``"0-4"`` -> [0, 1, 2, 3, 4]; ``"0,3,7"``; ``"2"``; ranges and lists mix (``"0-2,5"``)."""
    seeds: list[int] = []
    try:
        for part in str(text).split(","):
            part = part.strip()
            first, dash, last = part.partition("-")
            if dash:
                low, high = int(first), int(last)
                if high < low:
                    raise ValueError
                seeds.extend(range(low, high + 1))
            else:
                seeds.append(int(part))
    except ValueError:
        raise SweepError(f"bad --seeds {text!r}: give a range like 0-4 or a list like 0,1,5") from None
    if any(seed < 0 for seed in seeds) or len(set(seeds)) != len(seeds):
        raise SweepError(f"bad --seeds {text!r}: seeds must be distinct and non-negative")
    return seeds


def split_config(config: dict, algorithms: list[str]) -> dict[str, dict]:
    """Each algorithm's overrides: the config's common keys with its own section merged on top."""
    ALGORITHMS = teachers()
    if not isinstance(config, dict):
        raise SweepError("a sweep config must be a JSON object")
    sections = {key: value for key, value in config.items() if key in ALGORITHMS}
    stray = sorted(set(sections) - set(algorithms))
    if stray:
        raise SweepError(f"the sweep config sets keys for {stray}, which this sweep does not run")
    for name, section in sections.items():
        if not isinstance(section, dict):
            raise SweepError(f"the sweep config's {name!r} section must be a JSON object")
    common = {key: value for key, value in config.items() if key not in ALGORITHMS}
    return {name: layered(common, sections.get(name, {})) for name in algorithms}


@dataclasses.dataclass(frozen=True)
class SweepRun:
    algorithm: str
    seed: int
    path: Path


class Sweep:
    """The runs of ``algorithms`` x ``seeds`` at ``budget`` under ``out``.

    Without ``resume`` ``out`` must be empty or absent; with it, a sweep
    already in ``out`` must be the same sweep (algorithms, seeds, budget,
    config), and one that is not there yet starts.  Nothing is written
    before every run's config is checked.
    """

    def __init__(self, out, *, algorithms: list[str], seeds: list[int], budget: str = "quick",
                 config: dict | None = None, resume: bool = False):
        ALGORITHMS = teachers()
        self.out = Path(out)
        unknown = [name for name in algorithms if name not in ALGORITHMS]
        if unknown or not algorithms:
            raise SweepError(f"unknown algorithm(s) {unknown}; choose from {', '.join(ALGORITHMS)}")
        if len(set(algorithms)) != len(algorithms):
            raise SweepError("an algorithm is named twice in --algorithms")
        self.algorithms, self.seeds, self.budget = list(algorithms), list(seeds), budget
        self.config = dict(config or {})
        self.overrides = split_config(self.config, self.algorithms)
        engine_keys = {f.name for f in dataclasses.fields(CurriculumConfig)}
        for name, section in self.config.items():  # an algorithm's own section sets only what it has
            if name in ALGORITHMS:
                own = {f.name for f in dataclasses.fields(ALGORITHMS[name].Settings)}
                stray = sorted(set(section) - engine_keys - own)
                if stray:
                    raise SweepError(f"the sweep config's {name!r} section sets {stray}, which are not settings of "
                                     f"{name} or the engine; {name}'s: {sorted(own)}")
        for name, overrides in self.overrides.items():
            try:
                resolve(budget, overrides, algorithms=(name,))
            except ValueError as error:
                raise SweepError(f"{name}: {error}") from None
        self.runs = [SweepRun(name, seed, self.out / name / f"seed_{seed}") for seed in self.seeds
                     for name in self.algorithms]
        description = self.describe()
        stored_path = self.out / SWEEP_FILE
        if stored_path.is_file():
            if not resume:
                raise SweepError(f"{self.out} holds a sweep; add --resume to finish it")
            try:
                stored = json.loads(stored_path.read_text())
            except json.JSONDecodeError as error:
                raise SweepError(f"{stored_path} is unreadable ({error})") from None
            if {k: stored.get(k) for k in description} != description:
                raise SweepError(f"{self.out} holds another sweep ({_short(stored)}); give its arguments or another --out")
            self.fresh = False
        else:
            if self.out.exists() and (not self.out.is_dir() or any(self.out.iterdir())):
                raise SweepError(f"{self.out} is not empty and holds no sweep; use another --out")
            self.fresh = True

    def describe(self) -> dict:
        return {"kind": SWEEP_KIND, "algorithms": self.algorithms, "seeds": self.seeds, "budget": self.budget,
                "config": self.config,
                "runs": [{"algorithm": r.algorithm, "seed": r.seed, "path": str(r.path.relative_to(self.out))}
                         for r in self.runs]}

    def start(self) -> None:
        if self.fresh:
            self.out.mkdir(parents=True, exist_ok=True)
            path = self.out / SWEEP_FILE
            path.with_suffix(".tmp").write_text(json.dumps(self.describe(), indent=2))
            path.with_suffix(".tmp").replace(path)
            self.fresh = False

    def status(self) -> list[dict]:
        return [{"algorithm": r.algorithm, "seed": r.seed, **run_status(r.path)} for r in self.runs]

    # ------------------------------------------------------------ one machine
    def run_here(self, pool, *, progress: bool = True, tensorboard: bool = True) -> list[dict]:
        """Every unfinished run, one after another, on ``pool``; returns the final status rows."""
        from tqdm import tqdm

        self.start()
        statuses = self.status()
        bar = tqdm(total=len(self.runs), initial=sum(s["status"] == "finished" for s in statuses), unit="run",
                   desc="sweep", disable=not progress, position=0, dynamic_ncols=True)
        for run, status in zip(self.runs, statuses):
            if status["status"] == "finished":
                continue  # never touched again
            bar.set_postfix_str(f"{run.algorithm} seed {run.seed}")
            started = status["status"] != "pending"
            curriculum = CurriculumRun(teacher(run.algorithm), run.path, budget=self.budget,
                                       config_overrides=None if started else self.overrides[run.algorithm],
                                       seed=None if started else run.seed, resume=started, tensorboard=tensorboard)
            curriculum.run(pool, progress=progress, bar_position=1)
            bar.update(1)
        bar.close()
        return self.status()

    # ------------------------------------------------------------ a cluster
    def run_on_cluster(self, address: str, *, workers: int | None = None, cpus: int, progress: bool = True,
                       poll_s: float = 5.0, tensorboard: bool = True) -> list[dict]:
        """Every unfinished run side by side as ``poet run --address`` subprocesses, each with its CPU share."""
        from tqdm import tqdm

        self.start()
        pending = [r for r, s in zip(self.runs, self.status()) if s["status"] != "finished"]
        slots, share = side_by_side(cpus, len(pending), workers)
        config_dir = self.out / "configs"
        config_dir.mkdir(exist_ok=True)
        bar = tqdm(total=len(self.runs), initial=len(self.runs) - len(pending), unit="run", desc="sweep",
                   disable=not progress, dynamic_ncols=True)
        running: dict = {}
        failures = []
        queue = list(pending)
        while queue or running:
            while queue and len(running) < slots:
                run = queue.pop(0)
                command = self._command(run, address, share, config_dir) + ([] if tensorboard else ["--no-tensorboard"])
                running[run] = subprocess.Popen(command,
                                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            time.sleep(poll_s)
            for run, process in list(running.items()):
                if process.poll() is not None:
                    del running[run]
                    if process.returncode != 0:
                        failures.append(f"{run.algorithm} seed {run.seed}: {_last_line(process.stderr.read())}")
                    bar.update(1)
            steps = sum(run_status(r.path)["charged"] for r in running)
            bar.set_postfix_str(f"{len(running)} running, {steps:,} steps in them")
        bar.close()
        if failures:
            raise SweepError(f"{len(failures)} run(s) failed; first: {failures[0]}")
        return self.status()

    def _command(self, run: SweepRun, address: str, workers: int, config_dir: Path) -> list[str]:
        command = [sys.executable, "-m", "poet", "run", run.algorithm, "--out", str(run.path), "--address", address,
                   "--workers", str(workers), "--no-progress"]
        if run_status(run.path)["status"] != "pending":
            return command + ["--resume"]
        config_file = config_dir / f"{run.algorithm}.json"
        config_file.write_text(json.dumps(self.overrides[run.algorithm]))
        return command + ["--budget", self.budget, "--seed", str(run.seed), "--config", str(config_file)]


def side_by_side(cpus: int, runs: int, workers: int | None = None) -> tuple[int, int]:
    """(runs at once, workers each) for ``runs`` runs on ``cpus`` CPUs: all at once if the CPUs allow,
    each with an equal share (at most ``workers``), at least one CPU each."""
    if runs <= 0:
        return 0, 0
    cpus = max(1, int(cpus))
    at_once = min(runs, cpus)
    share = max(1, cpus // at_once)
    if workers is not None:
        share = max(1, min(share, workers))
    return at_once, share


def _short(stored: dict) -> str:
    return f"{','.join(map(str, stored.get('algorithms', [])))} seeds {stored.get('seeds')} budget {stored.get('budget')}"


def _last_line(text: str) -> str:
    lines = [line for line in (text or "").splitlines() if line.strip()]
    return lines[-1] if lines else "no message"


def is_sweep(path) -> bool:
    return (Path(path) / SWEEP_FILE).is_file()


def sweep_progress(out) -> list[dict]:
    """One row per run of the sweep in ``out`` (in ``sweep.json``'s order): ``algorithm``, ``seed`` and
    ``poet.records.rundir.run_progress``'s numbers.  Reads only; SweepError if ``out`` holds no readable sweep."""
    out = Path(out)
    try:
        stored = json.loads((out / SWEEP_FILE).read_text())
        runs = [(str(r["algorithm"]), int(r["seed"]), out / r["path"]) for r in stored["runs"]]
    except FileNotFoundError:
        raise SweepError(f"{out} holds no sweep ({SWEEP_FILE} is missing)") from None
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError) as error:
        raise SweepError(f"{out / SWEEP_FILE} is unreadable ({error})") from None
    return [{"algorithm": algorithm, "seed": seed, **run_progress(path)} for algorithm, seed, path in runs]


def loop_time_left_s(rows: list[dict]) -> float:
    """Loop seconds the unfinished runs of ``rows`` still need, at the pace (loop seconds per charged env
    step) of the finished runs of the same algorithm, or of all finished runs for an algorithm none of whose
    runs has finished; while none has finished, at the pace so far of the runs in progress; NaN if no run has
    charged a step.  A run short of its first checkpoint, or stopped without one, counts as not started.
    """
    finished = [row for row in rows if row["status"] == "finished" and row["charged"] > 0]
    measured = finished or [row for row in rows if row["status"] == "in progress" and row["charged"] > 0]
    if not measured:
        return float("nan")

    def pace(group):
        return sum(row["loop_s"] for row in group) / sum(row["charged"] for row in group)

    overall = pace(measured)
    budget = max(row["budget"] for row in measured)  # a sweep has one budget
    left = 0.0
    for row in rows:
        if row["status"] == "finished":
            continue
        own = [f for f in finished if f["algorithm"] == row["algorithm"]]
        charged = 0 if row["status"] == "stopped" else row["charged"]  # without a checkpoint it starts again
        left += (pace(own) if own else overall) * max(0, budget - charged)
    return left
