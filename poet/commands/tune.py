"""``poet tune``: a study of one algorithm's settings on Optuna, each trial a ``poet run`` scored on the
validation terrains (``terrains.test_set.VALIDATION_SETS``), which no test set shares a level or a terrain
seed with, so tuning flatters no test.

A study directory holds

* ``study.db``: the Optuna study in SQLite (``optuna-dashboard sqlite:///DIR/study.db`` shows it);
* ``tune.json``: what the study is (algorithm, budget, space, base config, seed, trials, lag), written once;
* ``trials/NNNN/``: trial NNNN's run directory, ``trials/NNNN.json`` its config, ``trials/NNNN.log`` its output;
* ``trials.csv``, ``trials.png`` and ``trials_settings.png``: a row per trial, the objective per trial with the
  best so far, and the objective against each setting;
* ``best.json``: the best finished trial's settings, a ``poet run --config`` file.

A trial's objective is its success rate (no fall and at least 1 m) at its budget test, the mean over the two
validation sets (the hard region's levels and the broad draw); each periodic test reports the same number on
that test's terrains to the pruner (Optuna's median rule), the first test in each tenth of the budget at that
tenth's step.

Everything is a function of the study's seed: trial k's settings are drawn by a TPE sampler seeded from
(seed, k) that sees exactly the trials 0 .. k - lag (finished, by their index), and its pruning compares it with
those same trials, so trials can run ``lag`` side by side and still decide as one after another would.  A trial
cut short (the tuner killed) is started again from its run's checkpoint on ``--resume``, with the same
settings; its attempt in the database is marked failed, never counted as finished.
"""

from __future__ import annotations

import csv
import ctypes
import dataclasses
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from poet.curricula.engine.run_config import resolve
from poet.curricula.interface.registry import teacher
from poet.records.config import ConfigError, layered
from poet.records.rundir import held, holds_nothing, run_progress, run_status
from poet.records.scores import answers, success
from terrains.test_set import RUNS_DIR

TUNE_FILE = "tune.json"
STUDY_FILE = "study.db"
STUDY_NAME = "poet-tune"
OBJECTIVE = "validation success (mean of the hard-region and broad validation sets, at the budget)"
SPACES_DIR = RUNS_DIR / "tune"  # the default spaces, package data
STEPS = 10  # the pruner's steps: tenths of the budget
TOP_FRACTION = "ars.top_fraction"  # kept directions as a share of directions, so the two stay consistent


class TuneError(ValueError):
    """A study that cannot start or go on; the message is one line."""


# ------------------------------------------------------------------ the space
@dataclasses.dataclass(frozen=True)
class Parameter:
    """One setting of a space: ``kind`` "float" (``low``, ``high``, ``log``), "int" (``low``, ``high``) or
    "choice" (``choices``); ``key`` a config key (``ars.step_size``, ``fall_penalty``, ``random.population``)."""

    key: str
    kind: str
    low: float = 0.0
    high: float = 0.0
    log: bool = False
    choices: tuple = ()

    def distribution(self):
        from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

        if self.kind == "float":
            return FloatDistribution(self.low, self.high, log=self.log)
        if self.kind == "int":
            return IntDistribution(int(self.low), int(self.high), log=self.log)
        return CategoricalDistribution(list(self.choices))

    def ends(self) -> list:
        """The values whose validity stands for the whole range: its ends, or every choice."""
        return list(self.choices) if self.kind == "choice" else [self.low, self.high]

    def middle(self):
        """A value inside the range (its first choice), where the other settings sit while one is at an end:
        settings that bound each other (a lower and an upper bound whose ranges meet) are valid there."""
        if self.kind == "choice":
            return self.choices[0]
        middle = (self.low * self.high) ** 0.5 if self.log else (self.low + self.high) / 2
        return round(middle) if self.kind == "int" else middle


def read_space(path) -> list[Parameter]:
    """The parameters of a space file ``{"KEY": {"float": [low, high], "log": true} | {"int": [low, high]} |
    {"choice": [...]}}``; TuneError (one line) for a missing or malformed file."""
    path = Path(path)
    try:
        document = json.loads(path.read_text())
    except FileNotFoundError:
        raise TuneError(f"space file {path} does not exist") from None
    except (OSError, json.JSONDecodeError) as error:
        raise TuneError(f"space file {path} is not valid JSON: {error}") from None
    if not isinstance(document, dict) or not document:
        raise TuneError(f"space file {path} must be a non-empty JSON object of settings")
    parameters = []
    for key, spec in document.items():
        where = f"space file {path}: {key}"
        kinds = [kind for kind in ("float", "int", "choice") if isinstance(spec, dict) and kind in spec]
        if len(kinds) != 1 or set(spec) - {kinds[0], "log"}:
            raise TuneError(f"{where} must be {{\"float\": [low, high]}}, {{\"int\": [low, high]}} or "
                            "{\"choice\": [...]}, with \"log\": true for a log scale")
        kind, values, log = kinds[0], spec[kinds[0]], spec.get("log", False)
        if kind == "choice":
            if not isinstance(values, list) or not values or len(set(map(json.dumps, values))) != len(values):
                raise TuneError(f"{where}: choice must be a non-empty list of distinct values")
            parameters.append(Parameter(key, kind, choices=tuple(values)))
            continue
        numbers = (int,) if kind == "int" else (int, float)
        if (not isinstance(values, list) or len(values) != 2
                or not all(isinstance(v, numbers) and not isinstance(v, bool) for v in values) or values[0] >= values[1]
                or not isinstance(log, bool) or (log and values[0] <= 0)):
            raise TuneError(f"{where}: {kind} must be [low, high] with low < high ({kind} numbers; low > 0 with log)")
        parameters.append(Parameter(key, kind, low=values[0], high=values[1], log=log))
    return parameters


def space_file(space, algorithm: str) -> Path:
    """The space to read: a file, or a shipped space by name (``learner``, an algorithm's: ``runs/tune/NAME.json``);
    without one, ``algorithm``'s shipped space of its own settings, else the learner's."""
    if space:
        shipped = SPACES_DIR / f"{space}.json"
        return shipped if "/" not in str(space) and shipped.is_file() else Path(space)
    own = SPACES_DIR / f"{algorithm}.json"
    return own if own.is_file() else SPACES_DIR / "learner.json"


def overrides_of(values: dict) -> dict:
    """A config layer from parameter values by key: ``a.b`` under ``a`` (an engine group such as ``ars``, or an
    algorithm's section), a plain key at the top; ``ars.top_fraction`` as ``ars.top_directions``."""
    values = dict(values)
    fraction = values.pop(TOP_FRACTION, None)
    layer: dict = {}
    for key, value in values.items():
        head, dot, tail = key.partition(".")
        layer = layered(layer, {head: {tail: value}} if dot else {key: value})
    if fraction is not None:
        directions = layer.get("ars", {}).get("directions")
        if directions is None:
            raise ConfigError(f"{TOP_FRACTION} needs ars.directions in the same space")
        layer = layered(layer, {"ars": {"top_directions": max(1, round(float(fraction) * int(directions)))}})
    return layer


def check_space(parameters: list[Parameter], algorithm: str, budget: str, base: dict) -> None:
    """TuneError (one line) unless every parameter is a setting of ``algorithm`` whose every end (or choice) is a
    valid value at ``budget`` on top of ``base``, the others at their middles: nothing of a study is written
    before this passes. (A draw that breaks a bound between settings still fails its own trial, not the study.)"""
    keys = {p.key for p in parameters}
    if TOP_FRACTION in keys and "ars.directions" not in keys:
        raise TuneError(f"the space's {TOP_FRACTION} needs ars.directions in the same space")
    middle = {p.key: p.middle() for p in parameters}
    for parameter in parameters:
        if parameter.key == TOP_FRACTION and not all(0 < float(v) <= 1 for v in parameter.ends()):
            raise TuneError(f"the space's {TOP_FRACTION} must lie in (0, 1]")
        for value in parameter.ends():
            trial = {**middle, parameter.key: value}
            try:
                resolve(budget, layered(base, overrides_of(trial)), algorithms=(algorithm,))
            except (ConfigError, ValueError) as error:
                raise TuneError(f"the space's {parameter.key} = {value!r} is not a valid value: {error}") from None


def base_values(parameters: list[Parameter], algorithm: str, budget: str, base: dict) -> dict:
    """Each parameter's value in the settings a run at ``budget`` on ``base`` has (the untuned settings), for
    the baseline trial; TuneError (one line) for a value the space does not hold."""
    config, settings = resolve(budget, base, algorithms=(algorithm,))
    values = {}
    for parameter in parameters:
        head, dot, tail = parameter.key.partition(".")
        if parameter.key == TOP_FRACTION:
            value = config.ars.top_directions / config.ars.directions
        elif dot:
            value = getattr(settings[algorithm] if head == algorithm else getattr(config, head), tail)
        else:
            value = getattr(config, parameter.key)
        if parameter.kind == "choice":
            held = [c for c in parameter.choices if c == value or (isinstance(c, float) and abs(c - value) < 1e-9)]
            inside, value = bool(held), held[0] if held else value
        else:
            inside = parameter.low <= value <= parameter.high
        if not inside:
            raise TuneError(f"--baseline: the untuned {parameter.key} = {value!r} lies outside the space; widen "
                            "the space or leave --baseline out")
        values[parameter.key] = value
    return values


# ------------------------------------------------------------------ the study's identity
def study_identity(algorithm: str, budget: str, parameters: list[Parameter], base: dict, seed: int,
                   trials: int, lag: int, baseline: bool = False) -> dict:
    identity = {"kind": "poet-tune", "algorithm": algorithm, "budget": budget, "seed": seed, "trials": trials,
                "lag": lag, "objective": OBJECTIVE, "base_config": base,
                "space": {p.key: dataclasses.asdict(p) for p in parameters}, "baseline": baseline}
    return json.loads(json.dumps(identity))  # as tune.json holds it, to compare with a stored one


def check_resume(stored: dict, wanted: dict, out: Path) -> None:
    """TuneError unless the stored study is the one asked for (its trials may grow)."""
    for key in ("algorithm", "budget", "space", "base_config", "seed", "baseline"):
        if stored.get(key, False if key == "baseline" else None) != wanted[key]:  # older studies: no baseline
            shown = key.replace("_", " ")
            raise TuneError(f"{out} holds a study of another {shown} ({stored.get(key)!r} there); start a new "
                            "study in another folder")


# ------------------------------------------------------------------ a trial's scores
def trial_scores(run_dir: Path, budget_env_steps: int) -> tuple[dict, float | None]:
    """({pruner step: success} of the periodic validation tests so far, the objective at the budget or None)
    from a trial's ``test.csv``; success is averaged per test set, then over the sets."""
    import pandas as pd

    path = run_dir / "test.csv"
    if not path.is_file():
        return {}, None
    try:
        test = pd.read_csv(path)
    except (pd.errors.EmptyDataError, pd.errors.ParserError):
        return {}, None
    if test.empty:
        return {}, None
    test["success"] = success(test["distance_m"], test["fell"])

    def value(rows) -> float:
        per_set = [answers(own)["success"].mean() for _, own in rows.groupby("test_set", sort=True)]
        return float(sum(per_set) / len(per_set))

    # The test at iteration i is whole once metrics.csv has iteration i - 1's row, written after it: a test still
    # being written is not read.
    logged = _last_logged_iteration(run_dir)
    steps: dict[int, float] = {}
    periodic = test[test["at_budget"] == 0]
    for (iteration, env_steps), rows in periodic.groupby(["iteration", "env_steps"], sort=True):
        if iteration == 0 or iteration > logged + 1:
            continue  # the init policy's test (the same for every trial), or one not yet whole
        # The first test in each tenth of the budget: fixed once it is written, whenever the tuner reads it.
        steps.setdefault(min(STEPS - 1, int(STEPS * int(env_steps) // budget_env_steps)), value(rows))
    objective = None
    at_budget = test[test["at_budget"] == 1]
    if not at_budget.empty:
        iteration = int(at_budget["iteration"].max())
        objective = value(test[test["iteration"] == iteration])
    return steps, objective


def _last_logged_iteration(run_dir: Path) -> int:
    """The iteration of metrics.csv's last row, or -1 without one."""
    try:
        last = (run_dir / "metrics.csv").read_text().strip().splitlines()[-1].split(",")[0]
        return int(last)
    except (OSError, IndexError, ValueError):
        return -1


# ------------------------------------------------------------------ sampling and pruning, as functions of history
def memory_study(history, seed: int):
    """An in-memory study holding the finished trials ``history`` (FrozenTrials), sampling with TPE seeded by
    ``seed``: what trial k sees."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=seed),
                                pruner=pruner())
    for trial in history:
        study.add_trial(trial)
    return study


def pruner():
    import optuna

    return optuna.pruners.MedianPruner(n_startup_trials=4, n_warmup_steps=3)


def draw_settings(history, parameters: list[Parameter], seed: int) -> dict:
    """Trial settings by key, drawn by TPE from ``history``."""
    trial = memory_study(history, seed).ask({p.key: p.distribution() for p in parameters})
    return dict(trial.params)


def should_prune(history, parameters: list[Parameter], steps: dict) -> int | None:
    """The first pruner step at which a trial with intermediate values ``steps`` is pruned against ``history``
    (Optuna's median rule), or None."""
    study = memory_study(history, 0)
    trial = study.ask({p.key: p.distribution() for p in parameters})
    for step in sorted(steps):
        trial.report(steps[step], step)
        if trial.should_prune():
            return step
    return None


def trial_seed(seed: int, index: int) -> int:
    return int(np.random.SeedSequence([seed, index, 0x7E5E]).generate_state(1)[0])


# ------------------------------------------------------------------ the study
class Study:
    """One ``poet tune`` study directory; ``run()`` goes until every trial has finished."""

    def __init__(self, algorithm: str, out, *, trials: int, budget: str = "quick", space=None, config=None,
                 seed: int = 0, workers: int = 1, address: str | None = None, resume: bool = False,
                 poll_s: float = 2.0, baseline: bool = False):
        if trials < 1:
            raise TuneError("--trials must be at least 1")
        if workers < 1:
            raise TuneError("--workers must be at least 1")
        teacher(algorithm)  # TeacherUnavailable (one line) for an unknown algorithm
        self.algorithm, self.out, self.budget, self.seed = algorithm, Path(out), budget, int(seed)
        self.workers, self.address, self.poll_s = int(workers), address, poll_s
        self.base = dict(config or {})
        self.space_file = space_file(space, algorithm)
        self.parameters = read_space(self.space_file)
        try:
            self.config = resolve(budget, self.base, algorithms=(algorithm,))[0]
        except ConfigError as error:
            raise TuneError(f"--config: {error}") from None
        check_space(self.parameters, algorithm, budget, self.base)
        # Trial 0 runs the untuned settings, so that the study measures what its best has to beat.
        self.baseline = base_values(self.parameters, algorithm, budget, self.base) if baseline else None
        identity = study_identity(algorithm, budget, self.parameters, self.base, self.seed, int(trials), self.workers,
                                  baseline=bool(baseline))
        stored = self._stored()
        if stored is None:
            if resume:
                raise TuneError(f"{self.out} holds no study to resume")
            if not holds_nothing(self.out):
                raise TuneError(f"{self.out} exists and is not empty: choose a new folder for the study")
        else:
            if not resume:
                raise TuneError(f"{self.out} holds a study; add --resume to go on with it")
            check_resume(stored, identity, self.out)
            identity = {**identity, "lag": int(stored["lag"]), "trials": max(int(stored["trials"]), int(trials))}
        self.identity, self.lag, self.trials = identity, int(identity["lag"]), int(identity["trials"])
        self._check_database(stored is not None)

    def _stored(self) -> dict | None:
        path = self.out / TUNE_FILE
        if not path.is_file():
            if (self.out / STUDY_FILE).exists():
                raise TuneError(f"{self.out / STUDY_FILE} has no {TUNE_FILE} beside it: not a poet tune study")
            return None
        return read_identity(path)

    def _check_database(self, existing: bool) -> None:
        """TuneError unless an existing study's database opens and holds the study (read only)."""
        if not existing:
            return

        path = self.out / STUDY_FILE
        try:
            with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as connection:
                names = {row[0] for row in connection.execute("SELECT study_name FROM studies")}
        except sqlite3.Error as error:
            raise TuneError(f"{path} is not an Optuna study database ({error})") from None
        if STUDY_NAME not in names:
            raise TuneError(f"{path} holds no study named {STUDY_NAME!r}")

    # -------------------------------------------------------------- the database
    def _open(self):
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        storage = self.storage = optuna.storages.RDBStorage(f"sqlite:///{self.out / STUDY_FILE}",
                                                            engine_kwargs={"connect_args": {"timeout": 60}})
        return optuna.create_study(study_name=STUDY_NAME, storage=storage, direction="maximize",
                                   sampler=optuna.samplers.RandomSampler(seed=self.seed), load_if_exists=True)

    def _attempts(self, study) -> dict[int, object]:
        """The counted attempt of each trial index: its last attempt that was not cut short."""
        from optuna.trial import TrialState

        out = {}
        for trial in study.get_trials(deepcopy=False):
            if "index" in trial.user_attrs and trial.state != TrialState.RUNNING and \
                    not trial.user_attrs.get("cut_short"):
                out[int(trial.user_attrs["index"])] = trial
        return out

    def history(self, study, index: int) -> list:
        """What trial ``index`` sees: the finished (complete or pruned) trials 0 .. index - lag."""
        from optuna.trial import TrialState

        attempts = self._attempts(study)
        return [attempts[k] for k in sorted(attempts) if k <= index - self.lag
                and attempts[k].state in (TrialState.COMPLETE, TrialState.PRUNED)]

    # -------------------------------------------------------------- running
    def run(self) -> dict:
        """Every trial, ``workers`` side by side; returns the summary that ``best.json`` and the table hold.  The
        study's folder is held meanwhile: a second tuner on it is refused (``rundir.held``)."""
        with held(self.out):
            return self._run()

    def _run(self) -> dict:
        from optuna.trial import TrialState

        (self.out / "trials").mkdir(exist_ok=True)
        (self.out / TUNE_FILE).write_text(json.dumps(self.identity, indent=1) + "\n")  # trials may grow on resume
        study = self._open()
        cut = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.RUNNING]
        for trial in cut:  # the tuner was killed during these: counted as failed, started again below
            self.storage.set_trial_user_attr(trial._trial_id, "cut_short", True)
            self.storage.set_trial_state_values(trial._trial_id, TrialState.FAIL)
        resumed = {int(t.user_attrs["index"]): dict(t.params) for t in cut if "index" in t.user_attrs}
        running: dict[int, TrialProcess] = {}
        try:
            while True:
                done = self._attempts(study)
                waiting = [k for k in range(self.trials) if k not in done and k not in running]
                ready = [k for k in waiting if all(j in done for j in range(0, k - self.lag + 1))]
                while ready and len(running) < self.workers and ready[0] == min(waiting):
                    index = ready.pop(0)
                    waiting.remove(index)
                    running[index] = self._start(study, index, resumed.pop(index, None))
                if not running and not waiting:
                    break
                time.sleep(self.poll_s)
                for index in list(running):
                    if running[index].poll(study):
                        del running[index]
                        self.write_outputs(study)  # the tables as they stand, for a study that runs for days
        finally:
            for process in running.values():
                process.stop()
        return self.write_outputs(study)

    def _start(self, study, index: int, params: dict | None) -> "TrialProcess":
        history = self.history(study, index)
        if params is None and index == 0 and self.baseline is not None:
            params = dict(self.baseline)
        elif params is None:
            params = draw_settings(history, self.parameters, trial_seed(self.seed, index))
        study.enqueue_trial(params, user_attrs={"index": index})
        trial = study.ask({p.key: p.distribution() for p in self.parameters})
        overrides = layered(self.base, overrides_of(trial.params),
                            {"test_set_file": "validation_hard", "broad_test_set_file": "validation_broad"})
        name = f"{index:04d}"
        (self.out / "trials" / f"{name}.json").write_text(json.dumps(overrides, indent=1) + "\n")
        return TrialProcess(self, trial, index, history, self.out / "trials" / name)

    def command(self, run_dir: Path, resume: bool) -> list[str]:
        command = [sys.executable, "-m", "poet", "run", self.algorithm, "--out", str(run_dir), "--no-progress"]
        if resume:
            command.append("--resume")
        else:
            command += ["--budget", self.budget, "--config", str(run_dir.with_suffix(".json")), "--seed", str(self.seed)]
        return command + (["--address", self.address, "--workers", "1"] if self.address else ["--local"])

    # -------------------------------------------------------------- outputs
    def write_outputs(self, study) -> dict:
        """``trials.csv``, ``trials.png`` and ``best.json`` from the database; the summary."""
        from optuna.trial import TrialState

        attempts = self._attempts(study)
        finished = [row for row in study_status(self.out)["trials"] if row["state"] not in ("running", "waiting")]
        rows = trials_table(finished, self.parameters)
        write_trials_csv(rows, self.parameters, self.out / "trials.csv")
        complete = [attempts[k] for k in sorted(attempts) if attempts[k].state == TrialState.COMPLETE]
        summary = {"algorithm": self.algorithm, "budget": self.budget, "objective": OBJECTIVE,
                   "trials": len(rows), "complete": len(complete),
                   "pruned": sum(row["state"] == "pruned" for row in rows),
                   "failed": sum(row["state"] == "fail" for row in rows)}
        if complete:
            best = max(complete, key=lambda t: (float(t.value), -int(t.user_attrs["index"])))
            config = layered(self.base, overrides_of(best.params))
            (self.out / "best.json").write_text(json.dumps(config, indent=1) + "\n")
            summary.update({"best_trial": int(best.user_attrs["index"]), "best_value": float(best.value),
                            "best_params": dict(best.params)})
        plot_trials(rows, self.out / "trials.png", title=f"poet tune {self.algorithm} ({self.budget})")
        plot_settings(rows, self.parameters, self.out / "trials_settings.png",
                      title=f"poet tune {self.algorithm} ({self.budget})")
        return summary


class TrialProcess:
    """One trial's ``poet run`` subprocess, watched: its validation tests reported and pruned on, its end told."""

    def __init__(self, study: Study, trial, index: int, history: list, run_dir: Path):
        self.study, self.trial, self.index, self.history, self.run_dir = study, trial, index, history, run_dir
        self.reported: set[int] = set()
        self._read_size = -1  # test.csv's size when last read: a trial still running with it unchanged has nothing new
        resume = (run_dir / "run.json").is_file()
        log = open(run_dir.with_suffix(".log"), "a")
        self.process = subprocess.Popen(study.command(run_dir, resume), stdout=log, stderr=subprocess.STDOUT,
                                        preexec_fn=_die_with_parent)
        log.close()

    def poll(self, db_study) -> bool:
        """Report new tests, prune or tell the end; True when the trial is over."""
        from optuna.trial import TrialState

        test = self.run_dir / "test.csv"
        size = test.stat().st_size if test.is_file() else 0
        if size == self._read_size and self.process.poll() is None:
            return False
        self._read_size = size
        steps, objective = trial_scores(self.run_dir, self.study.config.budget_env_steps)
        pruned_at = should_prune(self.history, self.study.parameters, steps)
        for step in sorted(steps):
            if step not in self.reported and (pruned_at is None or step <= pruned_at):
                self.trial.report(steps[step], step)
                self.reported.add(step)
        if pruned_at is not None:
            self.stop()
            self.trial.set_user_attr("pruned_at_step", pruned_at)
            db_study.tell(self.trial, state=TrialState.PRUNED)
            return True
        code = self.process.poll()
        if code is None:
            return False
        if code == 0 and objective is not None:
            self.trial.set_user_attr("env_steps", _charged(self.run_dir))
            db_study.tell(self.trial, objective)
        else:
            self.trial.set_user_attr("exit_status", int(code))
            db_study.tell(self.trial, state=TrialState.FAIL)
        return True

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def _die_with_parent() -> None:
    """In a trial's process: be sent SIGTERM when the tuner dies (Linux's PR_SET_PDEATHSIG), so that a killed
    tuner leaves no trial running in a run directory that its resume will open."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)
    except (OSError, AttributeError):
        pass


def _charged(run_dir: Path) -> int:
    return int(run_status(run_dir)["charged"])


def is_study(path) -> bool:
    return (Path(path) / TUNE_FILE).is_file()


def read_identity(path: Path) -> dict:
    """A study's ``tune.json``; TuneError (one line) if it is unreadable or not a study's."""
    try:
        stored = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise TuneError(f"{path} is unreadable ({error})") from None
    if not isinstance(stored, dict) or stored.get("kind") != "poet-tune":
        raise TuneError(f"{path} is not a poet tune study")
    return stored


def study_status(out) -> dict:
    """Where the study in ``out`` stands, read only (it may be running): ``identity`` (tune.json) and ``trials``,
    a row per trial index: ``state`` (complete, pruned, fail, running or waiting), ``objective`` (a pruned trial's:
    its last test's), ``pruned_at_step``,
    ``charged`` env steps (a running trial's so far, from its run directory), ``budget``, ``loop_s`` (its run's loop
    seconds so far, from ``metrics.csv``) and its ``params``.
    TuneError (one line) for a folder that is not a study or a database that does not open."""
    import optuna
    from optuna.trial import TrialState

    out = Path(out)
    identity = read_identity(out / TUNE_FILE)
    counted, running = {}, {}
    if (out / STUDY_FILE).is_file():
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        try:  # SQLite's read-only mode: a status never writes to a study, running or not
            storage = optuna.storages.RDBStorage(f"sqlite:///file:{(out / STUDY_FILE).resolve()}?mode=ro&uri=true",
                                                 skip_table_creation=True)
            trials = optuna.load_study(study_name=STUDY_NAME, storage=storage).get_trials(deepcopy=False)
        except Exception as error:  # SQLAlchemy's and Optuna's errors alike: the database is not a study's
            raise TuneError(f"{out / STUDY_FILE} does not open as a poet tune study ({type(error).__name__})") \
                from None
        for trial in trials:
            if "index" not in trial.user_attrs or trial.user_attrs.get("cut_short"):
                continue
            (running if trial.state == TrialState.RUNNING else counted)[int(trial.user_attrs["index"])] = trial
    rows = []
    for index in range(int(identity.get("trials", 0))):
        trial = counted.get(index, running.get(index))
        row = {"trial": index, "state": "waiting", "objective": None, "pruned_at_step": None, "charged": 0,
               "budget": None, "loop_s": 0.0, "params": {}}
        if trial is not None:
            state = "running" if trial.state == TrialState.RUNNING else trial.state.name.lower()
            run_dir = out / "trials" / f"{index:04d}"
            progress = run_progress(run_dir)  # a tidied trial's (its checkpoint gone) by its metrics.csv
            row.update(state=state, params=dict(trial.params), pruned_at_step=trial.user_attrs.get("pruned_at_step"),
                       objective=None if trial.value is None else float(trial.value),  # pruned: its last test
                       charged=int(trial.user_attrs.get("env_steps", progress["charged"])), budget=progress["budget"],
                       loop_s=float(progress["loop_s"]))
        rows.append(row)
    return {"identity": identity, "trials": rows}


RECENT_TRIALS = 4  # whose pace the time left is estimated at: a study outlives machines and their load


TRIAL_COLUMNS = ("trial", "state", "objective", "pruned_at_step", "env_steps")


def trials_table(status_rows: list[dict], parameters: list[Parameter]) -> list[dict]:
    """``trials.csv``'s rows from ``study_status``'s: a row per trial begun (a running one's env steps so far),
    its settings in the space's order."""
    return [{"trial": row["trial"], "state": row["state"],
             "objective": "" if row["objective"] is None else round(row["objective"], 4),
             "pruned_at_step": "" if row["pruned_at_step"] is None else row["pruned_at_step"],
             "env_steps": row["charged"], **{p.key: row["params"].get(p.key, "") for p in parameters}}
            for row in status_rows if row["state"] != "waiting"]


def write_trials_csv(rows: list[dict], parameters: list[Parameter], path: Path) -> None:
    """``rows`` (``trials_table``'s) to ``path`` as CSV, atomically."""
    temporary = path.with_name(f".{path.name}.tmp")
    with open(temporary, "w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=[*TRIAL_COLUMNS, *(p.key for p in parameters)])
        writer.writeheader()
        writer.writerows(rows)
    os.replace(temporary, path)


def space_of(identity: dict) -> list[Parameter]:
    """The search space a study's ``tune.json`` holds."""
    return [Parameter(**{**fields, "choices": tuple(fields.get("choices", ()))}) for fields in identity["space"].values()]


def study_time_left_s(rows: list[dict], side: int = 1) -> float:
    """Wall seconds the study of ``rows`` (``study_status``'s) still needs with ``side`` trials at once, at the
    pace (loop seconds per charged env step) of its last ``RECENT_TRIALS`` finished trials: each waiting trial
    charged the finished trials' mean env steps (pruned as often as so far), each running one the rest of its
    budget.  NaN if no trial has finished."""
    finished = [row for row in rows if row["state"] in ("complete", "pruned", "fail") and row["charged"] > 0]
    if not finished:
        return float("nan")
    recent = finished[-RECENT_TRIALS:]
    pace = sum(row["loop_s"] for row in recent) / sum(row["charged"] for row in recent)
    mean_charged = sum(row["charged"] for row in finished) / len(finished)
    steps = sum(max(0, (row["budget"] or 0) - row["charged"]) for row in rows if row["state"] == "running")
    steps += mean_charged * sum(row["state"] == "waiting" for row in rows)
    return pace * steps / max(1, side)


def plot_trials(rows: list[dict], path: Path, *, title: str) -> None:
    """The objective of each finished trial by its index (pruned ones at their last report, hollow) and the best
    complete one so far."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(7, 4), dpi=120)
    best, line = float("-inf"), []
    for row in rows:
        if row["state"] == "complete":
            best = max(best, float(row["objective"]))
            axis.plot(row["trial"], float(row["objective"]), "o", color="tab:blue")
        elif row["state"] == "pruned" and row["objective"] != "":
            axis.plot(row["trial"], float(row["objective"]), "o", mfc="none", color="tab:gray")
        line.append(best if best > float("-inf") else float("nan"))
    axis.plot([], [], "o", color="tab:blue", label="complete")
    axis.plot([], [], "o", mfc="none", color="tab:gray", label="pruned (its last test)")
    axis.plot([row["trial"] for row in rows], line, "-", color="tab:orange", label="best so far")
    axis.set_xlabel("trial")
    axis.set_ylabel("validation success at the budget")
    axis.set_title(title)
    axis.legend(loc="lower right")
    _save(figure, path)


def plot_settings(rows: list[dict], parameters: list[Parameter], path: Path, *, title: str) -> None:
    """The objective of each finished trial against each setting of the space, a panel per setting (complete
    trials filled, pruned ones hollow at their last report; a log axis where the space samples on one)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    columns = min(4, max(1, len(parameters)))
    lines = -(-len(parameters) // columns)
    figure, axes = plt.subplots(lines, columns, figsize=(3.4 * columns, 2.8 * lines), dpi=120, squeeze=False,
                                sharey=True)
    for axis, parameter in zip(axes.flat, parameters):
        for state, style in (("complete", {"color": "tab:blue"}), ("pruned", {"mfc": "none", "color": "tab:gray"})):
            points = [(row[parameter.key], float(row["objective"])) for row in rows if row["state"] == state
                      and row["objective"] != "" and row.get(parameter.key, "") != ""]
            if parameter.kind == "choice":  # categories at their places in the space
                places = {str(choice): k for k, choice in enumerate(parameter.choices)}
                points = [(places[str(value)], objective) for value, objective in points]
            axis.plot([float(v) for v, _ in points], [o for _, o in points], "o", **style)
        if parameter.kind == "choice":
            axis.set_xticks(range(len(parameter.choices)), [str(c) for c in parameter.choices])
        elif parameter.log:
            axis.set_xscale("log")
            axis.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())  # the decades only: legible
        axis.set_xlabel(parameter.key)
    for axis in axes.flat[len(parameters):]:
        axis.set_visible(False)
    for axis in axes[:, 0]:
        axis.set_ylabel("validation success")
    figure.suptitle(f"{title}: the objective against each setting (hollow: pruned, at its last test)")
    _save(figure, path)


def _save(figure, path: Path) -> None:
    """The figure to ``path`` whole (a temporary file, then ``os.replace``), then closed."""
    import matplotlib.pyplot as plt

    figure.tight_layout()
    temporary = path.with_name(f".{path.stem}.tmp.png")
    figure.savefig(temporary)
    plt.close(figure)
    os.replace(temporary, path)
