"""Pre-training on flat ground with pushes and random friction (``poet pretrain``).

A run directory holds:

* ``run.json``: the config, seed and project version (written once);
* ``checkpoint.npz``: parameters, normaliser and loop counters after the
  last finished iteration, replaced atomically after every
  ``checkpoint_every`` iterations;
* ``metrics.csv``: one row per iteration;
* ``best.npz`` (best evaluation reward so far), ``final.npz`` and
  ``snapshots/iteration_NNNNN.npz`` policies (every ``snapshot_every``
  iterations, for choosing a policy afterwards on held-out seeds).

Every iteration is a function of (parameters, normaliser, run seed,
iteration number), so ``--resume`` continues exactly where a killed run
stopped.
"""

from __future__ import annotations

import csv
import dataclasses
import time
from pathlib import Path

import numpy as np

from envs.commands import check_command_settings
from poet.learner.ars import ARSConfig, Pair, ars_iteration, evaluate_policies
from poet.learner.training_settings import TrainingSettings
from poet.learner.workers import EpisodeSpec, PolicyBatch
from poet.records.config import ConfigError, from_dict, to_dict
from poet.records.run_events import run_events
from poet.records.rundir import (
    RunDirectoryError,
    held,
    init_policy_record,
    read_checkpoint,
    read_run_json,
    require_new,
    start_csv,
    truncate_csv,
    warn_if_other_arithmetic,
    write_checkpoint,
    write_run_json,
)
from policies.files import controller_metadata, load_policy, save_policy
from policies.network import HIDDEN_SIZE, num_parameters
from policies.normalizer import RunningStats
from terrains import FLAT

METRICS_COLUMNS = (
    "iteration", "wall_time_s", "env_steps", "mean_rollout_reward", "max_rollout_reward", "mean_objective",
    "rollout_falls", "eval_reward", "eval_distance_m", "eval_falls", "step_size", "noise", "reward_std", "push_std",
    "eval_abs_heading_deg", "eval_yaw_rate_error",
)

# The event-file tag (group, name) of each metrics column after the first three (iteration, time, env steps).
EVENT_TAGS = (("rollout", "reward_mean"), ("rollout", "reward_max"), ("rollout", "objective_mean"),
              ("rollout", "falls"), ("eval", "reward"), ("eval", "distance_m"), ("eval", "falls"),
              ("ars", "step_size"), ("ars", "noise"), ("ars", "reward_std"), ("train", "push_std"),
              ("eval", "abs_heading_deg"), ("eval", "yaw_rate_error"))


@dataclasses.dataclass
class PretrainConfig(TrainingSettings):
    """What ``poet pretrain`` optimises and how; see docs/ars.md.  The settings it shares with the curricula
    (pushes, friction, the strong push, shaping, ARS, evaluation) are ``TrainingSettings``'."""

    ars: ARSConfig = dataclasses.field(
        default_factory=lambda: ARSConfig(
            directions=16, top_directions=8, step_size=0.005, noise=0.01, select_first=True, first_noise=0.06,
            first_directions=64,
        )
    )
    iterations: int = 600
    push_ramp_iterations: int = 100  # push std grows linearly from 0 over these iterations
    # Start from this policy file's parameters and normaliser instead of from
    # zero (a second phase of a run; the file's provenance goes into every
    # policy this run writes).  ``ars.select_first`` then does not apply.
    # Empty: from zero parameters.
    init_policy: str = ""
    reward_shift: float = 0.0  # per step, added to the objective
    # Commands (envs.commands): the share of training episodes that turn at a
    # constant rate from U(-max_turn_rate, max_turn_rate) or run the heading
    # loop (the rest walk straight with a zero command).  Evaluation runs the
    # heading loop, and with eval_turn_rate > 0 also one episode each at +-
    # that rate (loop off), whose mean |yaw rate - command| is the metrics'
    # eval_yaw_rate_error.
    turn_probability: float = 0.0
    loop_probability: float = 0.0
    max_turn_rate: float = 0.5
    eval_turn_rate: float = 0.0
    warmup_episodes: int = 4  # zero-policy episodes that initialise the normaliser
    checkpoint_every: int = 1
    snapshot_every: int = 25  # also keep the policy of every this many iterations (snapshots/), 0 = never

    def __post_init__(self):
        self.check_training_settings()
        if self.iterations < 0 or self.checkpoint_every < 1:
            raise ValueError("iterations >= 0 and checkpoint_every >= 1")
        check_command_settings(heading_gain=self.heading_gain, turn_probability=self.turn_probability,
                               loop_probability=self.loop_probability, max_turn_rate=self.max_turn_rate)
        if self.eval_turn_rate < 0:
            raise ValueError("eval_turn_rate must be at least 0")


def _seed(*words) -> int:
    return int(np.random.SeedSequence(list(words)).generate_state(1)[0])


class Pretraining:
    """The pre-training loop over a pool of rollout workers."""

    def __init__(self, out_dir, *, config: PretrainConfig | None = None, seed: int | None = None,
                 iterations: int | None = None, resume: bool = False):
        """``config`` and ``seed`` None mean: the defaults (new run) or the stored ones (``resume``)."""
        self.out = Path(out_dir)
        self.resume = resume
        if resume:
            stored = read_run_json(self.out, advice="; start a new run with --init from a migrated policy "
                                                     "(poet policy migrate)")
            warn_if_other_arithmetic(self.out, stored)
            try:
                stored_config = from_dict(PretrainConfig, stored["config"], where="stored config")
                stored_seed = int(stored["seed"])
            except (KeyError, TypeError, ValueError, ConfigError) as error:
                raise RunDirectoryError(f"{self.out / 'run.json'} is unreadable ({error})") from None
            # Only the iteration budget may change on resume.
            if config is not None and dataclasses.replace(config, iterations=stored_config.iterations) != stored_config:
                raise RunDirectoryError(f"{self.out} was started with another config; resume without --config")
            if seed is not None and seed != stored_seed:
                raise RunDirectoryError(f"{self.out} was started with seed {stored_seed}, not {seed}")
            self.config, self.seed = stored_config, stored_seed
        else:
            require_new(self.out)
            self.config, self.seed = config or PretrainConfig(), 0 if seed is None else seed
        if iterations is not None:
            self.config = dataclasses.replace(self.config, iterations=iterations)
        self.shaping = self.config.shaping(reward_shift=self.config.reward_shift)
        self.ars = dataclasses.replace(self.config.ars, select_first=False) if self.config.init_policy else self.config.ars
        # Read now, so a bad file fails before anything is written; a resumed
        # run takes it from run.json and no longer needs the file.
        self.init_policy_metadata, self._init_state = None, None
        if resume:
            self.init_policy_metadata = stored.get("init_policy")
        elif self.config.init_policy:
            params, stats, init_metadata = load_policy(self.config.init_policy)
            try:
                self._init_state = self.config.fitted(params, stats)
            except ValueError as error:
                raise ConfigError(f"{self.config.init_policy}: {error}") from None
            self.init_policy_metadata = init_policy_record(self.config.init_policy, init_metadata)

    # ------------------------------------------------------------------ state
    def _settings(self, iteration: int = 0) -> dict:
        ramp = self.config.push_ramp_iterations
        push_std = self.config.push_std * (min(1.0, iteration / ramp) if ramp > 0 else 1.0)
        return {"random_pushes": self.config.random_pushes and push_std > 0, "push_std": push_std,
                "randomize_friction": self.config.randomize_friction, "max_steps": self.config.episode_steps,
                "strong_push_probability": self.config.strong_push_probability,
                "strong_push_force": self.config.strong_push_force, "start_yaw_range": self.config.start_yaw_range,
                "heading_gain": self.config.heading_gain, "turn_probability": self.config.turn_probability,
                "loop_probability": self.config.loop_probability, "max_turn_rate": self.config.max_turn_rate,
                "stance_widening": self.config.stance_widening}

    def _start_fresh(self, pool) -> dict:
        write_run_json(self.out, {"config": to_dict(self.config), "seed": self.seed,
                                  "init_policy": self.init_policy_metadata},
                       observation_size=self.config.observation_size)
        size = self.config.observation_size
        params = np.zeros(num_parameters(self.config.hidden_size or HIDDEN_SIZE, size))
        stats = RunningStats(size)
        steps = 0
        if self._init_state is not None:
            params, stats = self._init_state
        elif self.config.warmup_episodes:
            settings = tuple(sorted(self._settings().items()))
            specs = [
                EpisodeSpec(policy=0, seed=_seed(self.seed, 7, i), encoding=FLAT, terrain_seed=0, settings=settings,
                            collect_stats=True)
                for i in range(self.config.warmup_episodes)
            ]
            for outcome in pool.run(PolicyBatch(params=(params,), stats=(stats,)), specs):
                stats.merge(outcome.stats)
                steps += outcome.steps
        start_csv(self.out / "metrics.csv", METRICS_COLUMNS)
        state = {"params": params, "stats": stats, "iteration": 0, "env_steps": steps, "wall_time": 0.0,
                 "best_eval_reward": -np.inf}
        self._checkpoint(state)
        return state

    def _checkpoint(self, state: dict) -> None:
        write_checkpoint(self.out, {}, dict(
            params=state["params"], obs_count=np.float64(state["stats"].count), obs_mean=state["stats"].mean,
            obs_m2=state["stats"].m2, iteration=np.int64(state["iteration"]), env_steps=np.int64(state["env_steps"]),
            wall_time=np.float64(state["wall_time"]), best_eval_reward=np.float64(state["best_eval_reward"])))

    def _load_checkpoint(self) -> dict:
        _, state = read_checkpoint(self.out)
        stats = RunningStats(count=float(state["obs_count"]), mean=state["obs_mean"], m2=state["obs_m2"])
        iteration = int(state["iteration"])
        self._truncate_metrics(iteration)
        return {"params": state["params"], "stats": stats, "iteration": iteration,
                "env_steps": int(state["env_steps"]), "wall_time": float(state["wall_time"]),
                "best_eval_reward": float(state["best_eval_reward"])}

    def _truncate_metrics(self, iteration: int) -> None:
        """Drop rows of iterations after the checkpoint: they will be run again."""
        truncate_csv(self.out / "metrics.csv", lambda row: int(row[0]) < iteration)

    def _policy_metadata(self, state: dict, kind: str) -> dict:
        metadata = {"kind": kind, "config": to_dict(self.config), "seed": self.seed, "iteration": state["iteration"],
                    "env_steps": state["env_steps"], "trained_by": "poet pretrain",
                    **controller_metadata(self.config.stance_widening)}
        if self.init_policy_metadata is not None:
            metadata["init_policy"] = self.init_policy_metadata
        return metadata

    # ------------------------------------------------------------------ loop
    def run(self, pool, *, progress: bool = True, tensorboard: bool = True) -> dict:
        """Train to the iteration budget; the run directory is held meanwhile (``rundir.held``)."""
        with held(self.out):
            return self._run(pool, progress=progress, tensorboard=tensorboard)

    def _run(self, pool, *, progress: bool, tensorboard: bool) -> dict:
        from tqdm import tqdm

        state = self._load_checkpoint() if self.resume else self._start_fresh(pool)
        # Events past the checkpoint (an attempt killed before its next checkpoint) are hidden from readers.
        events = run_events(self.out, enabled=tensorboard, resumed_at_step=state["env_steps"] if self.resume else None)
        config = self.config
        bar = tqdm(total=config.iterations, initial=min(state["iteration"], config.iterations), disable=not progress,
                   unit="it", dynamic_ncols=True)
        started = time.perf_counter() - state["wall_time"]
        while state["iteration"] < config.iterations:
            iteration = state["iteration"]
            pair = Pair(state["params"], state["stats"], FLAT, 0, self._settings(iteration), self.shaping)
            update = ars_iteration(pool, [pair], config=self.ars, run_seed=self.seed, iteration=iteration)[0]
            evaluation_settings = {"random_pushes": False, "randomize_friction": True, "max_steps": config.episode_steps,
                                   "heading_gain": config.heading_gain, "stance_widening": config.stance_widening}
            turns = [rate for rate in (config.eval_turn_rate, -config.eval_turn_rate) if config.eval_turn_rate > 0]
            outcomes = evaluate_policies(
                pool, [update.params], [update.stats],
                [{"policy": 0, "seed": _seed(self.seed, 11, iteration, i), "encoding": FLAT, "terrain_seed": 0,
                  "settings": evaluation_settings}
                 for i in range(config.eval_episodes)]
                + [{"policy": 0, "seed": _seed(self.seed, 13, iteration, i), "encoding": FLAT, "terrain_seed": 0,
                    "settings": {**evaluation_settings, "heading_gain": 0.0, "yaw_rate_command": rate}}
                   for i, rate in enumerate(turns)],
            )
            evaluation, turning = outcomes[: config.eval_episodes], outcomes[config.eval_episodes :]
            state = {
                "params": update.params, "stats": update.stats, "iteration": iteration + 1,
                "env_steps": state["env_steps"] + update.env_steps + sum(e.steps for e in outcomes),
                "wall_time": time.perf_counter() - started, "best_eval_reward": state["best_eval_reward"],
            }
            eval_reward = float(np.mean([e.reward for e in evaluation]))
            eval_distance = float(np.mean([e.distance for e in evaluation]))
            row = [iteration, round(state["wall_time"], 2), state["env_steps"], round(update.mean_reward, 4),
                   round(update.max_reward, 4), round(update.mean_objective, 4), update.falls, round(eval_reward, 4),
                   round(eval_distance, 4), int(sum(e.fell for e in evaluation)), self.ars.step_at(iteration),
                   self.ars.noise_at(iteration), round(update.reward_std, 4), pair.settings["push_std"],
                   round(float(np.mean([abs(e.final_heading_deg) for e in evaluation])), 2),
                   round(float(np.mean([abs(e.mean_yaw_rate - e.mean_yaw_rate_command) for e in turning])), 4)
                   if turning else ""]
            with open(self.out / "metrics.csv", "a", newline="") as stream:
                csv.writer(stream).writerow(row)
            events.scalars({f"{group}/{name}": value for (group, name), value in zip(EVENT_TAGS, row[3:])},
                           state["env_steps"])
            if eval_reward > state["best_eval_reward"]:
                state["best_eval_reward"] = eval_reward
                save_policy(self.out / "best.npz", state["params"], state["stats"], self._policy_metadata(state, "best"))
            if config.snapshot_every and state["iteration"] % config.snapshot_every == 0:
                save_policy(self.out / "snapshots" / f"iteration_{state['iteration']:05d}.npz", state["params"],
                            state["stats"], self._policy_metadata(state, "snapshot"))
            if state["iteration"] % config.checkpoint_every == 0 or state["iteration"] == config.iterations:
                events.flush()  # before the checkpoint: a resume continues after what it trusts
                self._checkpoint(state)
            bar.update(1)
            bar.set_postfix(eval_m=f"{eval_distance:.2f}", eval_r=f"{eval_reward:.1f}", falls=update.falls)
        bar.close()
        events.close()
        save_policy(self.out / "final.npz", state["params"], state["stats"], self._policy_metadata(state, "final"))
        return state
