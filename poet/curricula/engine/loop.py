"""The curriculum loop: a teacher (``poet.curricula.interface.teacher``) and the ARS learner, until the budget is spent.

Each iteration: the teacher's lesson (``ask``), ARS runs it
(``School.train``), the teacher is told (``tell``), then the test set when
due, ``metrics.csv`` and the teacher's logs, and the checkpoint.

A run directory holds:

* ``run.json``: algorithm, budget, config (the engine's settings and the
  algorithm's section), seed, project and observation versions, the init
  policy's provenance, the test sets (written once);
* ``metrics.csv``: a row per iteration (``METRICS_COLUMNS``: env steps by
  purpose, wall time, the training rollouts' objective and falls, active
  envs, archive size, envs admitted, agents replaced, last test score);
* ``test.csv``: every test-set episode (``heldout.TEST_COLUMNS``);
* ``archive.csv``: every env the run trained on, active or retired;
* ``progress.csv``: the teacher's named numbers per iteration (ladder
  levels, ramp positions, cell scores, children passing the criterion);
* the teacher's own logs (``transfers.csv`` for open- and close-POET);
* ``agents/*.npz``: the current agents, policy files with provenance;
* ``agents_at_budget/*.npz``: the agents of the last iteration that ended
  within the budget (the budget test's);
* ``checkpoint.npz``: everything needed to resume (the teacher's typed
  state with its agents' arrays, the archive, counters), replaced
  atomically after every iteration.

Every random choice of iteration i comes from ``(run seed, i)``, and ARS's
from ``(run seed, ARS step)``, so a resumed run repeats exactly what the
killed one would have done.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from poet.curricula.engine.heldout import HeldOutTests
from poet.curricula.engine.run_config import resolve, stored_config
from poet.curricula.engine.school import School, iteration_rng, lesson_numbers
from poet.curricula.interface.state import StateError, decode, encode
from poet.curricula.interface.teacher import ScoresAgents
from poet.curricula.parts.archive import Archive
from poet.curricula.parts.population import Agent
from poet.curricula.parts.sources import DEFAULT_GRID, load_grid
from poet.records.budget import PURPOSES, Budget
from poet.records.config import ConfigError
from poet.records.run_events import NoEvents, archive_spread_image, run_events
from poet.records.rundir import (
    RunDirectoryError,
    append_csv,
    csv_header,
    file_sha256,
    held,
    init_policy_record,
    read_checkpoint,
    read_run_json,
    recorded_path,
    require_new,
    run_status,
    start_csv,
    truncate_csv,
    warn_if_other_arithmetic,
    write_checkpoint,
    write_run_json,
)
from poet.records.scores import TEST_COLUMNS, test_scalars
from policies import PRETRAINED_FLAT
from policies.files import PolicyFileError, controller_metadata, load_policy, save_policy
from terrains import load_encodings
from terrains.test_set import BROAD_TEST_SET, DEFAULT_TEST_SET, set_file

CHECKPOINT_FORMAT = 2  # 1: before the teacher interface
METRICS_COLUMNS = ("iteration", "wall_time_s", "env_steps", *[f"steps_{p}" for p in PURPOSES],
                   "rollout_objective_mean", "rollout_objective_max", "rollout_falls", "active_envs", "archive_size",
                   "envs_admitted", "agents_replaced", "test_distance_m", "test_falls")
PROGRESS_COLUMNS = ("iteration", "env_steps", "name", "value")


@dataclasses.dataclass
class LoopState:
    """The engine's part of a checkpoint; the teacher's is ``teacher.state``."""

    iteration: int
    budget: Budget
    wall_time: float = 0.0
    last_test: dict = dataclasses.field(default_factory=dict)


class CurriculumRun:
    """One run of one teacher (a ``Teacher`` subclass) in one directory; ``run(pool)`` goes until the budget is
    spent."""

    def __init__(self, algorithm, out_dir, *, budget: str = "quick", config_overrides: dict | None = None,
                 seed: int | None = None, init_policy: str | None = None, resume: bool = False,
                 tensorboard: bool = True):
        self.algorithm, self.out, self.resume, self._restart = algorithm, Path(out_dir), resume, False
        self.tensorboard, self.events = tensorboard, NoEvents()
        self._stored = {}
        if resume:
            stored = self._stored = read_run_json(self.out, required=("seed", "budget", "config", "init_policy"))
            warn_if_other_arithmetic(self.out, stored)
            if stored.get("algorithm") != algorithm.name:
                raise RunDirectoryError(f"{self.out} holds a {stored.get('algorithm')!r} run, not {algorithm.name!r}")
            if config_overrides or init_policy or (seed is not None and seed != stored["seed"]):
                raise RunDirectoryError(f"{self.out}: a resumed run keeps its config, seed and init policy; "
                                        "resume without --config, --seed and --init")
            self.budget_name, self.seed = stored["budget"], int(stored["seed"])
            try:
                self.config, settings = resolve(self.budget_name, stored["config"], algorithms=(algorithm.name,))
            except ConfigError as error:
                raise RunDirectoryError(f"{self.out}/run.json: {error}") from None
            self.init_metadata = stored["init_policy"]
            self._init_agent = None
            status = run_status(self.out)
            if status["status"] == "finished" and not (self.out / "checkpoint.npz").is_file():
                raise RunDirectoryError(f"{self.out} has finished ({status['charged']} of {status['budget']} env "
                                        "steps) and its checkpoint has been removed: there is nothing to resume")
            # Killed before its first checkpoint: it starts again from the beginning.
            self._restart = not (self.out / "checkpoint.npz").is_file()
            if self._restart:
                self._init_agent = self._read_init_again()
        else:
            require_new(self.out)
            self.budget_name, self.seed = budget, 0 if seed is None else int(seed)
            self.config, settings = resolve(budget, config_overrides, algorithms=(algorithm.name,))
            path = str(init_policy or PRETRAINED_FLAT)
            params, stats, metadata = load_policy(path)
            self._init_agent = Agent("init", *self._fitted(params, stats, path), origin=_init_origin(path))
            self.init_metadata = init_policy_record(path, metadata)
        self.settings = settings[algorithm.name]
        # Read the grid and test sets now: a bad file fails before anything is written.
        self.grid = load_grid(self.config.grid_file or DEFAULT_GRID) if algorithm.uses_grid else []
        test_set_path = set_file(self.config.test_set_file, DEFAULT_TEST_SET)
        broad_test_set_path = set_file(self.config.broad_test_set_file, BROAD_TEST_SET)
        self.test_set, self.broad_test_set = load_encodings(test_set_path), load_encodings(broad_test_set_path)
        if self.config.broad_test_terrains > len(self.broad_test_set):
            raise ConfigError(f"broad_test_terrains is {self.config.broad_test_terrains} but the broad test set has "
                             f"{len(self.broad_test_set)} terrains")
        for key, terrains, path in (("test_set", self.test_set, test_set_path),
                                    ("broad_test_set", self.broad_test_set, broad_test_set_path)):
            if resume and self._stored.get(key) != terrains:
                # Scores on another test set would not be comparable with the rows already in test.csv.
                raise RunDirectoryError(f"{self.out} was scored on another test set than {path}: "
                                        "it cannot be resumed on this one")
        header = tuple(csv_header(self.out / "test.csv")) if resume and (self.out / "test.csv").is_file() else None
        if header is not None and header != TEST_COLUMNS:
            raise RunDirectoryError(f"{self.out}/test.csv has the columns of an older version "
                                    f"({','.join(header)}): this run cannot be resumed by this version")
        self.tests = HeldOutTests(config=self.config, seed=self.seed, handmade=self.test_set,
                                  broad=self.broad_test_set, path=self.out / "test.csv")

    def _read_init_again(self) -> Agent:
        """The init policy of a run killed before its first checkpoint, read again from where run.json says
        (inside the project: this checkout's copy); RunDirectoryError if its bytes are not the ones recorded."""
        path = recorded_path(self.init_metadata["path"])
        recorded = self.init_metadata.get("sha256")
        if recorded is not None and (not path.is_file() or file_sha256(path) != recorded):
            raise RunDirectoryError(f"{self.out}: its init policy {self.init_metadata['path']} is missing or changed "
                                    "since the run started; start the run again")
        params, stats, _ = load_policy(path)
        return Agent("init", *self._fitted(params, stats, path), origin=_init_origin(path))

    def _fitted(self, params: np.ndarray, stats, path) -> tuple:
        """The init policy's (parameters, statistics) with the config's GRU size and foot contacts."""
        try:
            return self.config.fitted(params, stats)
        except ValueError as error:
            raise ConfigError(f"init policy {path}: {error}") from None

    @property
    def log_names(self) -> list[str]:
        """The CSV logs besides metrics and test: progress and the teacher's own."""
        return ["progress.csv", *[f"{name}.csv" for name in self.algorithm.logs]]

    def _write_run_json(self) -> None:
        write_run_json(self.out, {
            "algorithm": self.algorithm.name, "budget": self.budget_name, "seed": self.seed,
            "config": stored_config(self.config, self.algorithm.name, self.settings),
            "init_policy": self.init_metadata, "test_set": self.test_set, "broad_test_set": self.broad_test_set},
            observation_size=self.config.observation_size)

    def school(self, pool, budget: Budget, archive: Archive) -> School:
        return School(config=self.config, seed=self.seed, pool=pool, budget=budget, archive=archive,
                      init_agent=self._init_agent, grid=self.grid, scoring=issubclass(self.algorithm, ScoresAgents))

    def rng(self, iteration: int, purpose: int = 0) -> np.random.Generator:
        """The generator of an iteration's random choices (``school.iteration_rng``)."""
        return iteration_rng(self.seed, iteration, purpose)

    # ------------------------------------------------------------ the loop
    def run(self, pool, *, progress: bool = True, bar_position: int | None = None) -> LoopState:
        """Iterate until the budget is spent; ``bar_position`` places the progress bar under a sweep's.  The run
        directory is held meanwhile: another process that would write it is refused (``rundir.held``)."""
        with held(self.out):
            return self._run(pool, progress=progress, bar_position=bar_position)

    def _run(self, pool, *, progress: bool, bar_position: int | None) -> LoopState:
        from tqdm import tqdm

        if self.resume and not self._restart:
            state, school, teacher = self._load_checkpoint(pool)
            # Events past the checkpoint (an attempt killed before its next checkpoint) are hidden from readers.
            self.events = run_events(self.out, enabled=self.tensorboard, resumed_at_step=state.budget.charged)
        else:
            self._write_run_json()
            self.events = run_events(self.out, enabled=self.tensorboard, resumed_at_step=-1 if self._restart else None)
            for name, columns in (("metrics.csv", METRICS_COLUMNS), ("test.csv", TEST_COLUMNS)):
                start_csv(self.out / name, columns)
            for name in self.log_names:  # from an attempt killed before its first checkpoint
                (self.out / name).unlink(missing_ok=True)
            state = LoopState(0, Budget(self.config.budget_env_steps))
            school = self.school(pool, state.budget, Archive())
            teacher = self.algorithm(school, self.settings)
            teacher.start()
            school.archive.release_unadded()
            self._test(pool, state, teacher.agents())
            self._save(state, school, teacher)
        started = time.perf_counter() - state.wall_time
        limit = self.config.budget_env_steps
        bar = tqdm(total=limit, initial=min(state.budget.charged, limit), disable=not progress, unit="step",
                   unit_scale=True, dynamic_ncols=True, desc=f"{self.algorithm.name}", position=bar_position,
                   leave=bar_position is None)
        while not state.budget.exhausted:
            before, archived = state.budget.charged, len(school.archive)
            # The agents as they are within the budget: if this iteration crosses it, they take the budget test.
            within = (state.iteration, before, [agent.copy() for agent in teacher.agents()])
            school.iteration = state.iteration
            agents_before = {agent.name: agent for agent in teacher.agents()}
            lesson = school.admit(teacher.ask(self.rng(state.iteration)),
                                  retire_the_rest=not self.algorithm.keeps_own_archive)
            results = school.train(lesson)
            report = teacher.tell(lesson, results)
            replaced = report.agents_replaced
            if replaced is None:  # the engine counts: agents that are other objects under the same name
                replaced = sum(agent is not agents_before.get(agent.name, agent) for agent in teacher.agents())
            school.archive.release_unadded()
            state.iteration += 1
            state.wall_time = time.perf_counter() - started
            if state.budget.exhausted:
                self._budget_test(pool, state, *within)
            if state.iteration % self.config.test_every == 0 or state.budget.exhausted:
                self._test(pool, state, teacher.agents())
            row = {**lesson_numbers(results), "active_envs": len(teacher.active_env_ids()),
                   "archive_size": len(school.archive), "envs_admitted": len(school.archive) - archived,
                   "agents_replaced": int(replaced)}
            self._append_logs(state, row, report)
            self._save(state, school, teacher, scalars=_iteration_scalars(state, row, report))
            bar.update(min(state.budget.charged, limit) - min(before, limit))
            if state.last_test:
                bar.set_postfix(test_m=f"{state.last_test['distance']:.2f}", falls=state.last_test["falls"])
        bar.close()
        self.events.close()
        return state

    def _test(self, pool, state: LoopState, agents: list[Agent]) -> None:
        steps, summary = self.tests.run(pool, agents, iteration=state.iteration, env_steps=state.budget.charged)
        state.budget.add("test", steps)
        state.last_test = summary

    def _save_agent(self, folder: Path, agent: Agent, iteration: int, env_steps: int) -> None:
        save_policy(folder / f"{agent.name}.npz", agent.params, agent.stats, {
            "kind": "curriculum agent", "trained_by": f"poet run {self.algorithm.name}", "seed": self.seed,
            "budget": self.budget_name, "iteration": iteration, "env_steps": env_steps,
            "origin": agent.origin, "init_policy": self.init_metadata,
            **controller_metadata(self.config.stance_widening)})

    def _budget_test(self, pool, state: LoopState, iteration: int, env_steps: int, agents: list[Agent]) -> None:
        """Both test sets whole for the agents of the last iteration that ended within the budget.

        Comparisons at the budget use the test at or before it, so every run
        has one there, whatever ``test_every`` is; a periodic test already
        taken at that iteration is completed, not repeated.  Those agents are
        also saved, in ``agents_at_budget/``, to be scored at equal cost.
        """
        for agent in agents:
            self._save_agent(self.out / "agents_at_budget", agent, iteration, env_steps)
        missing = self.tests.missing_at_budget(iteration)
        if missing:
            steps, _ = self.tests.run(pool, agents, iteration=iteration, env_steps=env_steps, at_budget=True,
                                      terrains=missing)
            state.budget.add("test", steps)

    def _append_logs(self, state: LoopState, row: dict, report) -> None:
        steps = state.budget.steps
        values = [state.iteration - 1, round(state.wall_time, 2), state.budget.charged, *[steps[p] for p in PURPOSES],
                  _round(row["rollout_objective_mean"]), _round(row["rollout_objective_max"]), row["rollout_falls"],
                  row["active_envs"], row["archive_size"], row["envs_admitted"], row["agents_replaced"],
                  _round(state.last_test.get("distance")), state.last_test.get("falls", "")]
        append_csv(self.out / "metrics.csv", [values])
        head = [state.iteration - 1, state.budget.charged]
        if report.progress:
            append_csv(self.out / "progress.csv", [head + [name, _round(value)] for name, value in report.progress.items()],
                       columns=PROGRESS_COLUMNS)
        for name, columns in self.algorithm.logs.items():
            records = report.logs.get(name) or []
            if records:
                append_csv(self.out / f"{name}.csv", [head + [_round(r[c]) if isinstance(r[c], float) else r[c]
                                                              for c in columns] for r in records],
                           columns=("iteration", "env_steps", *columns))

    # ------------------------------------------------------------ checkpoints
    def _save(self, state: LoopState, school: School, teacher, *, scalars: dict | None = None) -> None:
        """archive.csv, agents/, the iteration's events and the checkpoint, the checkpoint last (it is what a
        resume trusts)."""
        school.archive.write_csv(self.out / "archive.csv", measured=self.algorithm.archive_columns)
        agents = teacher.agents()
        for agent in agents:
            self._save_agent(self.out / "agents", agent, state.iteration, state.budget.charged)
        names = {a.name for a in agents}
        for stale in (self.out / "agents").glob("*.npz"):
            if stale.stem not in names:
                stale.unlink()
        self._write_events(state, scalars or {})
        document, arrays = encode(teacher.state)
        write_checkpoint(self.out, {
            "format": CHECKPOINT_FORMAT, "iteration": state.iteration, "ars_step": school.ars_step,
            "budget": state.budget.to_json(), "archive": school.archive.to_json(), "teacher": document,
            "wall_time": state.wall_time, "last_test": state.last_test}, arrays)

    def _write_events(self, state: LoopState, scalars: dict) -> None:
        """The iteration's scalars and each test taken in it, at the charged env steps; the archive's spread
        image at each periodic test.  Flushed before the checkpoint, so a resume never loses them."""
        step = state.budget.charged
        self.events.scalars(scalars, step)
        for env_steps, rows in self.tests.take_results():
            if any(int(row[-1]) for row in rows):  # the budget test: both sets whole, with a test taken there
                self.events.scalars(test_scalars(self.tests.rows_of(int(rows[0][0])), prefix="budget_test"),
                                    env_steps)
                continue
            self.events.scalars(test_scalars(rows), env_steps)
            if self.events.enabled:
                self.events.image("archive/spread", archive_spread_image(self.out / "archive.csv"), env_steps)
        self.events.flush()

    def _load_checkpoint(self, pool):
        document, arrays = read_checkpoint(self.out)
        if document.get("format") != CHECKPOINT_FORMAT:
            raise RunDirectoryError(f"{self.out}/checkpoint.npz was written by an older version (before the teacher "
                                    "interface): resume it with the version that started it")
        try:
            state = LoopState(int(document["iteration"]), Budget.from_json(document["budget"]),
                              float(document["wall_time"]), document["last_test"])
            school = self.school(pool, state.budget, Archive.from_json(document["archive"]))
            school.ars_step = int(document["ars_step"])
            teacher = self.algorithm(school, self.settings)
            teacher.state = decode(self.algorithm.State, document["teacher"], arrays)
        except StateError as error:
            raise RunDirectoryError(f"{self.out}: {error}") from None
        except (KeyError, TypeError, ValueError) as error:
            raise RunDirectoryError(f"checkpoint {self.out}/checkpoint.npz is unreadable ({error})") from None
        school.iteration = state.iteration
        self._truncate(state.iteration)
        return state, school, teacher

    def _truncate(self, iteration: int) -> None:
        """Drop rows written after the checkpoint: they will be written again."""
        # The budget test of iteration i is written during iteration i + 1, before that one's checkpoint.
        truncate_csv(self.out / "metrics.csv", lambda row: int(row[0]) < iteration)
        truncate_csv(self.out / "test.csv",
                     lambda row: int(row[0]) < iteration or (int(row[0]) == iteration and row[-1] != "1"))
        for name in self.log_names:
            if (self.out / name).is_file():
                truncate_csv(self.out / name, lambda row: int(row[0]) < iteration)


def _iteration_scalars(state: LoopState, row: dict, report) -> dict:
    """The event-file scalars of one iteration: charged steps by purpose, the ARS rollouts' rewards, the
    archive and the teacher's own state (``progress.csv``'s names)."""
    scalars = {f"steps/{purpose}": state.budget.steps[purpose] for purpose in PURPOSES}
    scalars.update({"steps/charged": state.budget.charged, "rollout/objective_mean": row["rollout_objective_mean"],
                    "rollout/objective_max": row["rollout_objective_max"], "rollout/falls": row["rollout_falls"],
                    "archive/size": row["archive_size"], "archive/active_envs": row["active_envs"],
                    "archive/admitted": row["envs_admitted"], "archive/agents_replaced": row["agents_replaced"],
                    "time/loop_s": state.wall_time})
    scalars.update({f"teacher/{name}": value for name, value in (report.progress or {}).items()})
    return scalars


def _init_origin(path) -> str:
    # The file's name only: the run's files must not depend on where the project is checked out.
    return f"init policy {Path(str(path)).name}"


def _round(value):
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return ""
    return round(float(value), 4)


__all__ = ["CurriculumRun", "LoopState", "PolicyFileError", "RunDirectoryError"]
