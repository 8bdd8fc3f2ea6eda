"""The curriculum engine: config, budgets, the run directory, checkpoints, the test set, the loop.

An algorithm (``poet/curricula/<name>.py``) provides ``initialise(run, pool)``
and ``iteration(run, pool, rng) -> dict``; everything else is here.

A run directory holds:

* ``run.json``: algorithm, budget, config, seed, project and observation
  versions, the init policy's provenance (written once);
* ``metrics.csv``: a row per outer iteration (env steps by purpose, wall
  time, scores, falls, active envs, admissions, transfers, last test score);
* ``test.csv``: every test-set episode (iteration, env steps, agent,
  terrain, terrain seed, episode, reward, distance, fell, final heading,
  test set, whether the budget test added it);
* ``archive.csv``: every env admitted, active or retired;
* ``transfers.csv`` (open- and close-POET): at every transfer step, each
  active env's incumbent agent and best challenger with their scores, and
  whether the env changed agent;
* ``progress.csv`` (levels, ramp): where each ladder or line stands;
* ``agents/*.npz``: the current agents, policy files with provenance;
* ``agents_at_budget/*.npz``: the agents of the last iteration that ended
  within the budget (the budget test's);
* ``checkpoint.npz``: everything needed to resume (agents' arrays plus one
  JSON document: population, archive, counters), replaced atomically after
  every iteration.

Every random choice of iteration i comes from ``(run seed, i)``, and ARS's
from ``(run seed, ARS step)``, so a resumed run repeats exactly what the
killed one would have done.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import time
from pathlib import Path

import numpy as np

from envs.commands import HEADING_GAIN
from envs.observation import OBSERVATION_VERSION, PREVIOUS_OBSERVATION_VERSIONS
from poet.ars import ARSConfig, Pair, ars_iteration
from poet.config import ConfigError, from_dict, to_dict
from poet.curricula.archive import Archive
from poet.curricula.budget import PURPOSES, Budget
from poet.curricula.criterion import MinimalCriterion
from poet.curricula.environment import Environment, derived_seed
from poet.curricula.population import Agent, Member, Population
from poet.curricula.scoring import EpisodeJob, run_jobs, score_agents
from poet.curricula.sources import DEFAULT_GRID, Mutation, load_grid
from poet.rollout import Shaping
from policies.files import PolicyFileError, atomic_save_npz, load_policy, save_policy
from policies.normalizer import RunningStats
from terrains import load_encodings
from terrains.test_set import BROAD_TEST_SET, DEFAULT_TEST_SET


class RunDirectoryError(ValueError):
    """A run directory that cannot be used as asked; the message is one line."""


@dataclasses.dataclass
class CurriculumConfig:
    """Every setting of a curriculum run; ``docs/curricula.md`` says which algorithm reads which."""

    budget_env_steps: int = 1_300_000  # charged env steps (all purposes but the test set)
    ars: ARSConfig = dataclasses.field(
        # 32 directions, top 16 (the thesis's): with 8 (top 4) the quick open generalist's test score fell
        # from 1.26 to 0.51 m in 0.44 M env steps; with 32 it rose (docs/curricula.md, first trials).
        default_factory=lambda: ARSConfig(directions=32, top_directions=16, step_size=0.003, noise=0.01))
    ars_steps: int = 2  # ARS steps per pair per outer iteration (the thesis: 10 for POET, M = 20 for the grid)
    population: int = 8  # pairs (POET) or env-list length (open generalist); close-POET takes this many grid cells
    grid_file: str = ""  # "" = runs/grid.json
    test_set_file: str = ""  # "" = runs/test_set.json, the hand-made hard frontier
    broad_test_set_file: str = ""  # "" = runs/test_set_broad.json, 60 terrains drawn over the whole encoding space
    terrain_seeds_per_env: int = 4
    eval_episodes: int = 2  # per (agent, env): criterion, transfers, grid scores
    # Open-ended generation.
    children: int = 8
    mutation_probability: float = 0.5
    mutation_scale: float = 0.15
    mc_lower: float = 15.0
    mc_upper: float = 35.0
    novelty_k: int = 5
    # Transfers (POET).
    transfer_every: int = 3
    transfer_margin: float = 2.0
    # Episodes per (agent, env) in a transfer's comparison; 0 = eval_episodes. At 2 the paired difference of two
    # agents has a std of 7.7, so a margin of 2.0 lets an equal challenger through 40% of the time
    # (docs/curricula.md, transfers); more episodes cost env steps, not yet measured at equal cost.
    transfer_episodes: int = 0
    # Grid sampling (specialists, generalist).
    sampling: str = "uniform"
    samples_per_iteration: int = 1
    # The open generalist's ARS step over its env list: "sequential" (each step on one env, in turn) or
    # "batched" (each direction on one env of the list). Sequential learned faster at equal env steps
    # (quick budget, 2 seeds each: test score 1.30 against 1.16 m at the end; docs/curricula.md).
    generalist_step: str = "sequential"
    # Baselines (docs/curricula.md): domain randomisation's box, terrain levels' rules, the ramp.
    random_type_probability: float = 0.5
    levels_promote_m: float = 1.3  # about 70% of what the pre-trained policy walks on flat ground (1.8 m)
    levels_demote_m: float = 0.6  # a third of it
    ramp_target: str = ""  # "" = one line per terrain type to the grid's hardest cell; else 8 comma-separated values
    ramp_step: float = 0.1
    ramp_success_m: float = 1.3
    # The test sets, not charged to the budget: every ``test_every`` iterations the hand-made set on
    # ``test_terrain_seeds`` terrain seeds and the broad set's first ``broad_test_terrains`` terrains on their
    # own seed; at the budget (the last iteration that ends within it) both sets whole (``CurriculumRun.run``).
    test_every: int = 5
    test_episodes: int = 1
    test_terrain_seeds: int = 2
    broad_test_terrains: int = 12
    # "per_terrain_seed": each terrain seed has its own episode seeds.  "shared": episode i has one seed on every
    # terrain seed, so on plain stairs (one map whatever the seed) the second seed's episodes are copies; the
    # runs committed before issue 20 were tested so.
    test_episode_seeds: str = "per_terrain_seed"
    # Env settings and shaping of training, as the pre-trained policy's last phase (pushes, kicks, friction,
    # fall penalty, progress, tilt).
    reward: str = "thesis"
    random_pushes: bool = True
    push_std: float = 30.0
    randomize_friction: bool = True
    strong_push_probability: float = 0.5
    strong_push_force: float = 4000.0
    start_yaw_range: float = 0.0
    # The heading loop (envs.commands) in training and in every evaluation, holding the heading along +x;
    # 0 turns it off (the yaw-rate command is then 0 throughout).
    heading_gain: float = HEADING_GAIN
    fall_penalty: float = 10.0
    progress_weight: float = 10.0
    progress_cap: float = 2.5
    tilt_weight: float = 0.2
    # 0: the heading loop holds the heading; with 0.8 the scores of the policy before steering were mostly
    # this term (docs/curricula.md, grid calibration).
    heading_weight: float = 0.0
    tracking_weight: float = 0.0  # per step, times max(0, 1 - |heading error| / pi) (poet.rollout.Shaping)
    episode_steps: int = 420  # shorter only for tests

    def __post_init__(self):
        if self.budget_env_steps < 1 or self.ars_steps < 1 or self.population < 1 or self.eval_episodes < 1:
            raise ValueError("budget_env_steps, ars_steps, population and eval_episodes must be at least 1")
        if self.test_every < 1 or self.test_episodes < 1 or self.test_terrain_seeds < 1 or self.children < 1:
            raise ValueError("test_every, test_episodes, test_terrain_seeds and children must be at least 1")
        from envs.rewards import REWARDS

        if self.reward not in REWARDS:
            raise ValueError(f"unknown reward {self.reward!r}; choose from {sorted(REWARDS)}")
        if self.push_std < 0 or self.strong_push_force < 0 or not 0 <= self.strong_push_probability <= 1:
            raise ValueError("push_std and strong_push_force must be at least 0, strong_push_probability in [0, 1]")
        if self.heading_gain < 0 or self.tracking_weight < 0:
            raise ValueError("heading_gain and tracking_weight must be at least 0")
        if self.ramp_target:
            parse_target(self.ramp_target)
        if not 0.0 < self.ramp_step <= 1.0:
            raise ValueError("ramp_step must be in (0, 1]")
        if self.levels_demote_m > self.levels_promote_m:
            raise ValueError("levels_demote_m must not exceed levels_promote_m")
        if self.broad_test_terrains < 0:
            raise ValueError("broad_test_terrains must be at least 0")
        if self.test_episode_seeds not in ("shared", "per_terrain_seed"):
            raise ValueError("test_episode_seeds must be 'shared' or 'per_terrain_seed'")
        if self.generalist_step not in ("batched", "sequential"):
            raise ValueError("generalist_step must be 'batched' or 'sequential'")
        if self.sampling not in ("uniform", "weighted"):
            raise ValueError("sampling must be 'uniform' or 'weighted'")
        if self.transfer_every < 1 or self.transfer_margin < 0 or self.samples_per_iteration < 1:
            raise ValueError("transfer_every >= 1, transfer_margin >= 0, samples_per_iteration >= 1")
        if self.transfer_episodes < 0:
            raise ValueError("transfer_episodes must be at least 0 (0 = eval_episodes)")
        if self.episode_steps < 1 or self.terrain_seeds_per_env < 1 or self.novelty_k < 1:
            raise ValueError("episode_steps, terrain_seeds_per_env and novelty_k must be at least 1")
        MinimalCriterion(self.mc_lower, self.mc_upper)
        Mutation(self.mutation_probability, self.mutation_scale)

    # -- what the parts are made of
    def shaping(self) -> Shaping:
        return Shaping(fall_penalty=self.fall_penalty, progress_weight=self.progress_weight,
                       progress_cap=self.progress_cap, tilt_weight=self.tilt_weight,
                       heading_weight=self.heading_weight, tracking_weight=self.tracking_weight)

    def training_settings(self) -> dict:
        return {"reward": self.reward, "random_pushes": self.random_pushes, "push_std": self.push_std,
                "randomize_friction": self.randomize_friction, "strong_push_probability": self.strong_push_probability,
                "strong_push_force": self.strong_push_force, "start_yaw_range": self.start_yaw_range,
                "heading_gain": self.heading_gain, "max_steps": self.episode_steps}

    def evaluation_settings(self) -> dict:
        """Evaluation, criterion, transfers and the test set: no pushes, facing the target, random friction."""
        return {"reward": self.reward, "random_pushes": False, "randomize_friction": True,
                "strong_push_probability": 0.0, "start_yaw_range": 0.0, "heading_gain": self.heading_gain,
                "max_steps": self.episode_steps}

    def criterion(self) -> MinimalCriterion:
        return MinimalCriterion(self.mc_lower, self.mc_upper)

    def mutation(self) -> Mutation:
        return Mutation(self.mutation_probability, self.mutation_scale)


# Budgets: what a run may spend, and the scale of the algorithms that fits it.
# ``seconds_per_million`` is this machine's measured cost (docs/curricula.md).
BUDGETS = {
    "smoke": {"budget_env_steps": 60_000, "population": 2, "children": 4, "ars_steps": 1, "eval_episodes": 1,
              "ars": {"directions": 4, "top_directions": 2}, "test_every": 2, "test_episodes": 1,
              "test_terrain_seeds": 1, "transfer_every": 2},
    "quick": {"budget_env_steps": 1_300_000},
    # The long settings with a budget where the long runs' open generalist led domain randomisation by more than
    # one test moves from the next (0.5 m over the last 1 M steps): docs/scripts/medium_budget.py.
    "medium": {"budget_env_steps": 4_000_000, "population": 16, "children": 16, "ars_steps": 3,
               "test_every": 5, "test_episodes": 2},
    "long": {"budget_env_steps": 20_000_000, "population": 16, "children": 16, "ars_steps": 3,
             "test_every": 5, "test_episodes": 2},
    "thesis": {"budget_env_steps": 900_000_000, "population": 32, "children": 32, "ars_steps": 10,
               "ars": {"directions": 32, "top_directions": 16}, "test_every": 10, "test_episodes": 2,
               "transfer_every": 1},
}
# Both workers here, in the loop: the mean over the quick runs of seed 1 (alone on the machine), 370-470 s.
SECONDS_PER_MILLION_STEPS = 410.0
STARTUP_MINUTES = 0.5  # Ray's start, the first and the last test: the smoke run's whole command took 0.85 min
# Minutes measured on this machine (2 workers), by (algorithm, budget): smoke is the whole command, quick the
# loop (metrics.csv's last wall_time_s; Ray's start and the last test add under a minute). docs/curricula.md.
MEASURED_MINUTES: dict[tuple[str, str], float] = {
    ("open-generalist", "smoke"): 0.85,
    ("specialists", "quick"): 10.5,
    ("generalist", "quick"): 8.8,
    ("close-poet", "quick"): 8.6,
    ("open-poet", "quick"): 10.5,
    ("open-generalist", "quick"): 8.5,
    ("random", "quick"): 9.7,
    ("levels", "quick"): 8.9,
    ("ramp", "quick"): 8.8,
    ("open-generalist", "long"): 161.3,  # the flagship, seed 0, over three sessions (part shared the machine)
    ("close-poet", "long"): 154.2,  # seed 0, over two sessions (part shared the machine)
}


def parse_target(text: str) -> tuple:
    """A ramp target: 8 comma-separated values in [0, 1]; ValueError (one line) if not."""
    from terrains.generate import validate_encoding

    try:
        values = [float(v) for v in str(text).split(",")]
    except ValueError:
        raise ValueError(f"ramp target {text!r} must be 8 comma-separated numbers") from None
    return tuple(float(v) for v in validate_encoding(values))


def budget_config(name: str, overrides: dict | None = None) -> CurriculumConfig:
    """The config of budget ``name`` with a config file's ``overrides`` on top (unknown keys refused)."""
    if name not in BUDGETS:
        raise ConfigError(f"unknown budget {name!r}; choose from {sorted(BUDGETS)}")
    merged = _merge(to_dict(CurriculumConfig()), BUDGETS[name])
    merged = _merge(merged, overrides or {}, check=True)
    return from_dict(CurriculumConfig, merged, where="config")


def _merge(base: dict, extra: dict, check: bool = False) -> dict:
    out = dict(base)
    for key, value in extra.items():
        if check and key not in base:
            raise ConfigError(f"unknown config key {key!r}; known: {sorted(base)}")
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            unknown = sorted(set(value) - set(base[key])) if check else []
            if unknown:
                raise ConfigError(f"unknown config key(s) {key}.{unknown}; known: {sorted(base[key])}")
            out[key] = {**base[key], **value}
        else:
            out[key] = value
    return out


@dataclasses.dataclass
class RunState:
    """What a checkpoint holds.  ``population`` members carry agents (POET, specialists) or not (generalists)."""

    iteration: int
    ars_step: int
    budget: Budget
    archive: Archive
    population: Population
    generalist: Agent | None = None
    extras: dict = dataclasses.field(default_factory=dict)  # algorithm-specific, JSON-able
    wall_time: float = 0.0
    last_test: dict = dataclasses.field(default_factory=dict)

    def agents(self) -> list[Agent]:
        """Every agent of the run: the generalist, or the members' agents."""
        return [self.generalist] if self.generalist is not None else self.population.agents()


METRICS_COLUMNS = ("iteration", "wall_time_s", "env_steps", *[f"steps_{p}" for p in PURPOSES], "mean_score",
                   "max_score", "rollout_falls", "active_envs", "archive_size", "admitted", "transfers",
                   "test_distance_m", "test_falls")
PROGRESS_COLUMNS = ("iteration", "env_steps", "name", "value")
# Logs only some algorithms write (levels and ramp; open- and close-POET), each with its header on first use.
OPTIONAL_LOGS = ("progress.csv", "transfers.csv")
TRANSFER_COLUMNS = ("iteration", "env_steps", "env_id", "incumbent", "incumbent_score", "challenger",
                    "challenger_score", "taken")
TEST_COLUMNS = ("iteration", "env_steps", "agent", "terrain", "terrain_seed", "episode", "reward", "distance_m",
                "fell", "final_heading_deg", "test_set", "at_budget")


def test_summary(rows, *, iteration: int, episodes_per_terrain: int) -> dict:
    """The run's test score from one test's ``test.csv`` rows (``TEST_COLUMNS`` order).

    The same answer as ``poet plot compare`` (``poet.analysis.answers``): one
    agent answers for itself; a population answers each test episode with the
    agent best on the episodes sharing neither its terrain seed nor its
    episode index, so that the number a run prints is not the best of many
    noisy means.  Returns the
    mean distance over terrains and the falls among the answering episodes
    (``episodes_per_terrain`` per terrain).
    """
    import pandas as pd

    from poet.analysis import answers

    answer = answers(pd.DataFrame(rows, columns=list(TEST_COLUMNS)))
    return {"iteration": iteration, "distance": float(answer["distance_m"].mean()),
            "falls": int(round(float(answer["fell"].sum()) * episodes_per_terrain))}


class CurriculumRun:
    """One run of one algorithm in one directory; ``run(pool)`` goes until the budget is spent."""

    def __init__(self, algorithm, out_dir, *, budget: str = "quick", config_overrides: dict | None = None,
                 seed: int | None = None, init_policy: str | None = None, resume: bool = False):
        from policies import PRETRAINED_FLAT

        self.algorithm, self.out, self.resume, self._restart = algorithm, Path(out_dir), resume, False
        self._stored = {}
        if resume:
            stored = self._stored = self._read_run_json()
            if stored.get("algorithm") != algorithm.name:
                raise RunDirectoryError(f"{self.out} holds a {stored.get('algorithm')!r} run, not {algorithm.name!r}")
            if config_overrides or init_policy or (seed is not None and seed != stored["seed"]):
                raise RunDirectoryError(f"{self.out}: a resumed run keeps its config, seed and init policy; "
                                        "resume without --config, --seed and --init")
            self.budget_name, self.seed = stored["budget"], int(stored["seed"])
            self.config = from_dict(CurriculumConfig, stored["config"], where="stored config")
            self.init_metadata = stored["init_policy"]
            self._init_agent = None
            # Killed before its first checkpoint: it starts again from the beginning.
            self._restart = not (self.out / "checkpoint.npz").is_file()
            if self._restart:
                params, stats, _ = load_policy(self.init_metadata["path"])
                self._init_agent = Agent("init", params, stats, origin=f"init policy {self.init_metadata['path']}")
        else:
            if self.out.exists() and (not self.out.is_dir() or any(self.out.iterdir())):
                raise RunDirectoryError(f"{self.out} is not empty (it holds another run); use --resume or another --out")
            self.budget_name, self.seed = budget, 0 if seed is None else int(seed)
            self.config = budget_config(budget, config_overrides)
            path = str(init_policy or PRETRAINED_FLAT)
            params, stats, metadata = load_policy(path)
            self._init_agent = Agent("init", params, stats, origin=f"init policy {path}")
            self.init_metadata = {"path": path, "metadata": metadata}
        # Read the grid and test set now: a bad file fails before anything is written.
        self.grid = load_grid(self.config.grid_file or DEFAULT_GRID) if algorithm.uses_grid else []
        self.test_set = load_encodings(self.config.test_set_file or DEFAULT_TEST_SET)
        self.broad_test_set = load_encodings(self.config.broad_test_set_file or BROAD_TEST_SET)
        if self.config.broad_test_terrains > len(self.broad_test_set):
            raise ValueError(f"broad_test_terrains is {self.config.broad_test_terrains} but the broad test set has "
                             f"{len(self.broad_test_set)} terrains")
        for key, terrains, path in (("test_set", self.test_set, self.config.test_set_file or DEFAULT_TEST_SET),
                                    ("broad_test_set", self.broad_test_set,
                                     self.config.broad_test_set_file or BROAD_TEST_SET)):
            if resume and self._stored.get(key) != terrains:
                # Scores on another test set would not be comparable with the rows already in test.csv.
                raise RunDirectoryError(f"{self.out} was scored on another test set than {path}: "
                                        "it cannot be resumed on this one")
        if resume and (self.out / "test.csv").is_file():
            with open(self.out / "test.csv", newline="") as stream:
                header = next(csv.reader(stream), [])
            if tuple(header) != TEST_COLUMNS:
                raise RunDirectoryError(f"{self.out}/test.csv has the columns of an older version "
                                        f"({','.join(header)}): this run cannot be resumed by this version")
        self.shaping = self.config.shaping()
        self.training_settings = self.config.training_settings()
        self.evaluation_settings = self.config.evaluation_settings()

    # ------------------------------------------------------------ run.json
    def _read_run_json(self) -> dict:
        path = self.out / "run.json"
        if not path.is_file():
            raise RunDirectoryError(f"{self.out} holds no run to resume (no run.json)")
        try:
            stored = json.loads(path.read_text())
            layout = stored.get("observation_version", PREVIOUS_OBSERVATION_VERSIONS[0])
            stored["seed"], stored["budget"], stored["config"]  # noqa: B018 - presence check
        except (json.JSONDecodeError, KeyError, TypeError, AttributeError) as error:
            raise RunDirectoryError(f"{path} is unreadable ({error})") from None
        if layout != OBSERVATION_VERSION:
            raise RunDirectoryError(f"{self.out} was trained on observation layout {layout!r}; this code has "
                                    f"{OBSERVATION_VERSION!r}: it cannot be resumed")
        return stored

    def _write_run_json(self) -> None:
        from poet import __version__

        self.out.mkdir(parents=True, exist_ok=True)
        (self.out / "run.json").write_text(json.dumps({
            "algorithm": self.algorithm.name, "budget": self.budget_name, "seed": self.seed,
            "config": to_dict(self.config), "project_version": __version__,
            "observation_version": OBSERVATION_VERSION, "init_policy": self.init_metadata,
            "test_set": self.test_set, "broad_test_set": self.broad_test_set}, indent=2))

    # ------------------------------------------------------------ helpers for algorithms
    def new_state(self, population: Population, *, generalist: Agent | None = None) -> RunState:
        return RunState(0, 0, Budget(self.config.budget_env_steps), Archive(), population, generalist)

    def init_agent(self, name: str) -> Agent:
        return self._init_agent.copy(name=name)

    def make_env(self, state: RunState, encoding, *, parent=None, name: str = "") -> Environment:
        return Environment.make(state.archive.next_id(), encoding, run_seed=self.seed, parent=parent,
                                created=state.iteration, name=name, seeds_per_env=self.config.terrain_seeds_per_env)

    def rng(self, state: RunState, purpose: int = 0) -> np.random.Generator:
        """The generator of this iteration's random choices (a pure function of seed, iteration, purpose)."""
        return np.random.default_rng([self.seed, state.iteration, purpose, 0xC0DE])

    def score(self, pool, state: RunState, agents, envs, *, purpose: str, episodes: int = 0):
        """``scoring.score_agents`` with this run's settings (``episodes`` each, 0 = ``eval_episodes``);
        charges the steps to ``purpose``."""
        code = PURPOSES.index(purpose)
        table = score_agents(pool, agents, envs, episodes=episodes or self.config.eval_episodes, run_seed=self.seed,
                             purpose=code, settings=self.evaluation_settings, shaping=self.shaping)
        state.budget.add(purpose, table.steps)
        return table

    def score_pairs(self, pool, state: RunState, agents, envs, *, purpose: str, fresh: bool = False) -> np.ndarray:
        """Scores (n,) of agent i on env i only, in one batch; charges the steps to ``purpose``.

        ``fresh``: on a second set of fixed episodes, not the ones ``score`` uses for ``purpose``.
        """
        code = PURPOSES.index(purpose) + (len(PURPOSES) if fresh else 0)
        jobs = [EpisodeJob(i, env.encoding, terrain_seed, seed)
                for i, env in enumerate(envs)
                for seed, terrain_seed in env.evaluation_episodes(self.seed, self.config.eval_episodes, purpose=code)]
        outcomes, steps = run_jobs(pool, agents, jobs, settings=self.evaluation_settings, shaping=self.shaping)
        state.budget.add(purpose, steps)
        return np.array([o.objective for o in outcomes]).reshape(len(envs), -1).mean(axis=1)

    def pair(self, agent: Agent, envs: list[Environment]) -> Pair:
        return Pair(agent.params, agent.stats, settings=self.training_settings, shaping=self.shaping,
                    envs=tuple((env.encoding, env.terrain_seeds) for env in envs))

    def ars_steps(self, pool, state: RunState, agents: list[Agent], env_lists: list[list[Environment]],
                  steps: int | None = None) -> dict:
        """``steps`` ARS steps (default ``ars_steps``) for every (agent, env list), all in one batch per step.

        Updates the agents in place; returns the last step's mean objective, its falls and the steps taken.
        """
        falls = 0
        updates = []
        for _ in range(self.config.ars_steps if steps is None else steps):
            pairs = [self.pair(agent, envs) for agent, envs in zip(agents, env_lists)]
            updates = ars_iteration(pool, pairs, config=self.config.ars, run_seed=self.seed, iteration=state.ars_step)
            state.ars_step += 1
            for agent, update in zip(agents, updates):
                agent.params, agent.stats = update.params, update.stats
                state.budget.add("optimisation", update.env_steps)
            falls = sum(u.falls for u in updates)
        return {"rollout_falls": falls,
                "mean_score": float(np.mean([u.mean_objective for u in updates])) if updates else float("nan"),
                "max_score": float(np.max([u.mean_objective for u in updates])) if updates else float("nan")}

    def generalist_steps(self, pool, state: RunState, envs: list[Environment]) -> dict:
        """``ars_steps`` ARS steps of the generalist over the env list ``envs``, as ``generalist_step`` says:
        sequential (each step on one env, the envs in turn across iterations) or batched (each direction
        on one env of the list, rewards centred per env)."""
        if self.config.generalist_step == "batched":
            return self.ars_steps(pool, state, [state.generalist], [envs])
        falls, row = 0, {}
        for _ in range(self.config.ars_steps):
            turn = state.extras.get("next_env", 0) % len(envs)
            state.extras["next_env"] = turn + 1
            row = self.ars_steps(pool, state, [state.generalist], [[envs[turn]]], steps=1)
            falls += row["rollout_falls"]
        return {**row, "rollout_falls": falls}

    # ------------------------------------------------------------ the loop
    def run(self, pool, *, progress: bool = True, bar_position: int | None = None) -> RunState:
        """Iterate until the budget is spent; ``bar_position`` places the progress bar under a sweep's."""
        from tqdm import tqdm

        if self.resume and not self._restart:
            state = self._load_checkpoint()
        else:
            self._write_run_json()
            for name, columns in (("metrics.csv", METRICS_COLUMNS), ("test.csv", TEST_COLUMNS)):
                with open(self.out / name, "w", newline="") as stream:
                    csv.writer(stream).writerow(columns)
            for name in OPTIONAL_LOGS:  # from an attempt killed before its first checkpoint
                (self.out / name).unlink(missing_ok=True)
            state = self.algorithm.initialise(self, pool)
            self._test(pool, state)
            self._save(state)
        started = time.perf_counter() - state.wall_time
        bar = tqdm(total=self.config.budget_env_steps, initial=min(state.budget.charged, self.config.budget_env_steps),
                   disable=not progress, unit="step", unit_scale=True, dynamic_ncols=True,
                   desc=f"{self.algorithm.name}", position=bar_position, leave=bar_position is None)
        while not state.budget.exhausted:
            before = state.budget.charged
            # The agents as they are within the budget: if this iteration crosses it, they take the budget test.
            within = (state.iteration, before, [agent.copy() for agent in state.agents()])
            row = self.algorithm.iteration(self, pool, state, self.rng(state))
            state.iteration += 1
            state.wall_time = time.perf_counter() - started
            if state.budget.exhausted:
                self._budget_test(pool, state, *within)
            if state.iteration % self.config.test_every == 0 or state.budget.exhausted:
                self._test(pool, state)
            self._append_metrics(state, row)
            self._save(state)
            bar.update(min(state.budget.charged, self.config.budget_env_steps) - min(before, self.config.budget_env_steps))
            if state.last_test:
                bar.set_postfix(test_m=f"{state.last_test['distance']:.2f}", falls=state.last_test["falls"])
        bar.close()
        return state

    def test_terrains(self, *, whole: bool = False) -> list[tuple[str, dict, int]]:
        """(test set name, terrain, terrain seeds) of a periodic test, or of the budget test (``whole``)."""
        broad = self.broad_test_set if whole else self.broad_test_set[: self.config.broad_test_terrains]
        return ([("handmade", terrain, self.config.test_terrain_seeds) for terrain in self.test_set]
                + [("broad", terrain, 1) for terrain in broad])

    def _test(self, pool, state: RunState, *, iteration: int | None = None, env_steps: int | None = None,
              agents: list[Agent] | None = None, terrains=None) -> None:
        """Every distinct agent on every test terrain and terrain seed; rows in test.csv (not charged).

        By default the periodic test of the run as it is now; the budget test
        passes the agents within the budget, their iteration and env steps,
        and the terrains they still lack (its rows are marked ``at_budget``).
        """
        at_budget = agents is not None
        agents = state.agents() if agents is None else agents
        iteration = state.iteration if iteration is None else iteration
        env_steps = state.budget.charged if env_steps is None else env_steps
        shared = self.config.test_episode_seeds == "shared"
        jobs = []
        for a, agent in enumerate(agents):
            for test_set, terrain, seeds in (self.test_terrains() if terrains is None else terrains):
                for k in range(seeds):
                    for episode in range(self.config.test_episodes):
                        index = episode if shared else k * self.config.test_episodes + episode
                        jobs.append(EpisodeJob(a, tuple(terrain["encoding"]), terrain["seed"] + k,
                                               derived_seed(self.seed, 0x7E57, index),
                                               (agent.name, terrain["name"], terrain["seed"] + k, episode, test_set)))
        outcomes, steps = run_jobs(pool, agents, jobs, settings=self.evaluation_settings, shaping=self.shaping)
        state.budget.add("test", steps)
        rows = [[iteration, env_steps, *job.label[:4], round(outcome.reward, 4), round(outcome.distance, 4),
                 int(outcome.fell), round(outcome.final_heading_deg, 2), job.label[4], int(at_budget)]
                for job, outcome in zip(jobs, outcomes)]
        with open(self.out / "test.csv", "a", newline="") as stream:
            csv.writer(stream).writerows(rows)
        if not at_budget:
            handmade = [row for row, job in zip(rows, jobs) if job.label[4] == "handmade"]
            state.last_test = test_summary(handmade, iteration=state.iteration, episodes_per_terrain=(
                self.config.test_terrain_seeds * self.config.test_episodes))

    def _save_agent(self, folder: Path, agent: Agent, iteration: int, env_steps: int) -> None:
        save_policy(folder / f"{agent.name}.npz", agent.params, agent.stats, {
            "kind": "curriculum agent", "trained_by": f"poet run {self.algorithm.name}", "seed": self.seed,
            "budget": self.budget_name, "iteration": iteration, "env_steps": env_steps,
            "origin": agent.origin, "init_policy": self.init_metadata})

    def _budget_test(self, pool, state: RunState, iteration: int, env_steps: int, agents: list[Agent]) -> None:
        """Both test sets whole for the agents of the last iteration that ended within the budget.

        Comparisons at the budget use the test at or before it, so every run
        has one there, whatever ``test_every`` is; a periodic test already
        taken at that iteration is completed, not repeated.  Those agents are
        also saved, in ``agents_at_budget/``, to be scored at equal cost.
        """
        for agent in agents:
            self._save_agent(self.out / "agents_at_budget", agent, iteration, env_steps)
        tested = iteration % self.config.test_every == 0
        already = {(name, terrain["name"]) for name, terrain, _ in self.test_terrains()} if tested else set()
        missing = [item for item in self.test_terrains(whole=True) if (item[0], item[1]["name"]) not in already]
        if missing:
            self._test(pool, state, iteration=iteration, env_steps=env_steps, agents=agents, terrains=missing)

    def _append_metrics(self, state: RunState, row: dict) -> None:
        steps = state.budget.steps
        values = [state.iteration - 1, round(state.wall_time, 2), state.budget.charged, *[steps[p] for p in PURPOSES],
                  _round(row.get("mean_score")), _round(row.get("max_score")), row.get("rollout_falls", 0),
                  len(set(state.population.env_ids())), len(state.archive), row.get("admitted", 0),
                  row.get("transfers", 0),
                  _round(state.last_test.get("distance")), state.last_test.get("falls", "")]
        with open(self.out / "metrics.csv", "a", newline="") as stream:
            csv.writer(stream).writerow(values)
        head = [state.iteration - 1, state.budget.charged]
        if row.get("progress"):  # levels and ramps: where each ladder or line stands after the iteration
            self._append_log("progress.csv", PROGRESS_COLUMNS,
                             [head + [name, _round(value)] for name, value in row["progress"].items()])
        if row.get("transfer_log"):  # open- and close-POET: every env's incumbent and best challenger
            self._append_log("transfers.csv", TRANSFER_COLUMNS, [
                head + [t["env_id"], t["incumbent"], _round(t["incumbent_score"]), t["challenger"],
                        _round(t["challenger_score"]), t["taken"]] for t in row["transfer_log"]])

    def _append_log(self, name: str, columns, rows) -> None:
        """Append rows to a log that only some algorithms write; its header comes with its first rows."""
        path = self.out / name
        new = not path.is_file()
        with open(path, "a", newline="") as stream:
            writer = csv.writer(stream)
            if new:
                writer.writerow(columns)
            writer.writerows(rows)

    # ------------------------------------------------------------ checkpoints
    def _save(self, state: RunState) -> None:
        """archive.csv, agents/ and the checkpoint, the checkpoint last (it is what a resume trusts)."""
        state.archive.write_csv(self.out / "archive.csv")
        agents = state.agents()
        for agent in agents:
            self._save_agent(self.out / "agents", agent, state.iteration, state.budget.charged)
        names = {a.name for a in agents}
        for stale in (self.out / "agents").glob("*.npz"):
            if stale.stem not in names:
                stale.unlink()
        arrays, slots = {}, []
        for index, agent in enumerate(agents):  # the generalist, or the members' agents in member order
            arrays.update({f"params_{index}": agent.params, f"count_{index}": np.float64(agent.stats.count),
                           f"mean_{index}": agent.stats.mean, f"m2_{index}": agent.stats.m2})
            slots.append({"name": agent.name, "origin": agent.origin})
        document = {"iteration": state.iteration, "ars_step": state.ars_step, "budget": state.budget.to_json(),
                    "archive": state.archive.to_json(), "capacity": state.population.capacity,
                    "members": [{"env_id": m.env_id, "agent": m.agent is not None} for m in state.population.members],
                    "generalist": state.generalist is not None, "agents": slots, "extras": state.extras,
                    "wall_time": state.wall_time, "last_test": state.last_test}
        atomic_save_npz(self.out / "checkpoint.npz", state=np.array(json.dumps(document)), **arrays)

    def _load_checkpoint(self) -> RunState:
        path = self.out / "checkpoint.npz"
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {key: data[key] for key in data.files}
            document = json.loads(str(arrays["state"]))
        except (OSError, ValueError, KeyError, EOFError) as error:
            raise RunDirectoryError(f"checkpoint {path} is missing or unreadable ({error})") from None
        agents = [Agent(slot["name"], arrays[f"params_{i}"],
                        RunningStats(count=float(arrays[f"count_{i}"]), mean=arrays[f"mean_{i}"], m2=arrays[f"m2_{i}"]),
                        slot["origin"]) for i, slot in enumerate(document["agents"])]
        generalist = agents.pop(0) if document["generalist"] else None
        members = []
        for member in document["members"]:
            members.append(Member(int(member["env_id"]), agents.pop(0) if member["agent"] else None))
        state = RunState(int(document["iteration"]), int(document["ars_step"]), Budget.from_json(document["budget"]),
                         Archive.from_json(document["archive"]), Population(int(document["capacity"]), members),
                         generalist, document["extras"], float(document["wall_time"]), document["last_test"])
        self._truncate(state.iteration)
        return state

    def _truncate(self, iteration: int) -> None:
        """Drop rows written after the checkpoint: they will be written again."""
        # The budget test of iteration i is written during iteration i + 1, before that one's checkpoint.
        def test_row(row):
            return int(row[0]) < iteration or (int(row[0]) == iteration and row[-1] != "1")
        for name, keep in (("metrics.csv", lambda row: int(row[0]) < iteration), ("test.csv", test_row),
                           ("progress.csv", lambda row: int(row[0]) < iteration),
                           ("transfers.csv", lambda row: int(row[0]) < iteration)):
            path = self.out / name
            if name in OPTIONAL_LOGS and not path.is_file():
                continue
            with open(path, newline="") as stream:
                rows = list(csv.reader(stream))
            kept = [rows[0]] + [row for row in rows[1:] if row and keep(row)]
            temporary = path.with_name(f".{name}.tmp")
            with open(temporary, "w", newline="") as stream:
                csv.writer(stream).writerows(kept)
            os.replace(temporary, path)


def _round(value):
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return ""
    return round(float(value), 4)


__all__ = ["BUDGETS", "CurriculumConfig", "CurriculumRun", "PolicyFileError", "RunDirectoryError", "RunState",
           "budget_config"]
