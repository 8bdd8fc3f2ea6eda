"""Benchmarks: ``poet bench env`` (simulation speed) and later ``poet bench ars``."""

from __future__ import annotations

import json
import multiprocessing
import os
import statistics
import tempfile
import time
import timeit
from importlib import resources

import numpy as np

from poet.records.budget import Budget
from terrains import FLAT, heightfield

ROUGH_ENCODING = (0.5, 0.5, 0.3, 0.4, 0.4, 0.5, 0.2, 0.5)


def pin_to_one_core() -> int:
    """Run this process (all its threads) on one core; returns the core."""
    core = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {core})
    return core


def rss_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def bench_env(*, steps: int = 1200, rounds: int = 5, seed: int = 0) -> dict:
    """Env speed against the bare physics-plus-PD loop, measured side by side in rounds.

    Each round times ``steps`` policy steps of a zero-action rollout on a rough
    terrain, then replays the joint targets that rollout produced through the
    PD loop alone (4 physics steps per target, nothing else) on the same robot
    and terrain from the same start; the medians over rounds are reported.
    ``physics_steps_per_s`` counts groups of 4 physics steps, so ``ratio`` is
    the share of the bare simulator's speed that the env keeps.
    """
    from envs import A1TerrainEnv
    from envs.a1 import PHYSICS_STEPS_PER_ACTION

    core = pin_to_one_core()
    env = A1TerrainEnv(encoding=ROUGH_ENCODING, terrain_seed=seed)
    zero = np.zeros(16)
    env_rates, physics_rates = [], []
    for round_index in range(rounds):
        env.reset(seed=seed + round_index)
        targets = np.empty((steps, 12))
        resets = set()
        start = time.perf_counter()
        for index in range(steps):
            _, _, terminated, truncated, _ = env.step(zero)
            targets[index] = env.joint_targets
            if terminated or truncated:
                env.reset(seed=seed + round_index)
                resets.add(index)
        env_rates.append(steps / (time.perf_counter() - start))

        # The replay resets where the rollout did, so both simulate the same motion.
        env.reset(seed=seed + round_index)
        start = time.perf_counter()
        for index in range(steps):
            for _ in range(PHYSICS_STEPS_PER_ACTION):
                env.pd_physics_step(targets[index])
            if index in resets:
                env.reset(seed=seed + round_index)
        physics_rates.append(steps / (time.perf_counter() - start))

    # Switching between two cached terrains.
    other = (0.2, 0.5, 0.1, 0.5, 0.3, 0.5, 0.0, 0.0)
    env.set_terrain(other, seed)
    switches = []
    for index in range(20):
        start = time.perf_counter()
        env.set_terrain(ROUGH_ENCODING if index % 2 == 0 else other, seed)
        switches.append(time.perf_counter() - start)

    heightfield(ROUGH_ENCODING, 10_000)  # warm caches of the noise packages
    generates = []
    for index in range(10):
        start = time.perf_counter()
        heightfield((1.0,) * 8, 20_000 + index)
        generates.append(time.perf_counter() - start)

    env_rate = statistics.median(env_rates)
    physics_rate = statistics.median(physics_rates)
    result = {
        "env_steps_per_s": round(env_rate, 1),
        "physics_steps_per_s": round(physics_rate, 1),
        "ratio": round(env_rate / physics_rate, 3),
        "terrain_switch_ms": round(1000 * statistics.median(switches), 2),
        "terrain_generate_ms": round(1000 * statistics.median(generates), 1),
        "rss_mb": round(rss_mb(), 1),
        "core": core,
        "steps_per_round": steps,
        "rounds": rounds,
    }
    env.close()
    return result


def _episodes_in_process(params, stats, seeds) -> None:
    from envs import A1TerrainEnv
    from poet.learner.rollout import run_episode
    from policies import GRUPolicy, Normalizer

    env = A1TerrainEnv(random_pushes=True, randomize_friction=True)
    policy = GRUPolicy(params, Normalizer(stats))
    for seed in seeds:
        run_episode(env, policy, seed=seed)
    env.close()


def bare_process_scaling(params, stats, *, episodes: int = 24) -> float:
    """How much faster two plain processes run ``episodes`` episodes than one (no Ray): the machine's own ceiling."""
    context = multiprocessing.get_context("spawn")

    def timed(splits) -> float:
        processes = [context.Process(target=_episodes_in_process, args=(params, stats, seeds)) for seeds in splits]
        start = time.perf_counter()
        for process in processes:
            process.start()
        for process in processes:
            process.join()
        return time.perf_counter() - start

    seeds = list(range(episodes))
    return timed([seeds]) / timed([seeds[0::2], seeds[1::2]])


def bench_ars(*, directions: int = 32, episodes_seed: int = 0, rounds: int = 1, bare_episodes: int = 24) -> dict:
    """One ARS iteration's wall time: in-process, through Ray with 1 worker, and with 2 workers.

    ``bare_two_process_scaling`` runs ``bare_episodes`` plain episodes in one
    process and split over two (no Ray): the speedup this machine itself
    allows, to read ``speedup`` against.

    All three run the same rollouts (same policy, seeds and perturbations).
    The policy is the shipped pre-trained one when present (realistic
    episode lengths), else zero parameters.
    """
    from poet.learner.ars import ARSConfig, Pair, ars_iteration
    from poet.learner.workers import LocalPool, RayPool, start_ray
    from policies import PRETRAINED_FLAT, GRUPolicy, Normalizer, RunningStats, load_policy
    from policies.network import NUM_PARAMETERS

    if PRETRAINED_FLAT.is_file():
        params, stats, _ = load_policy(PRETRAINED_FLAT)
        policy_name = "pretrained"
    else:
        params, stats, policy_name = np.zeros(NUM_PARAMETERS), RunningStats(), "zero"
    config = ARSConfig(directions=directions, top_directions=max(1, directions // 2))
    pair = Pair(params, stats, settings={"random_pushes": True, "randomize_friction": True})

    def iteration_time(pool) -> float:
        start = time.perf_counter()
        ars_iteration(pool, [pair], config=config, run_seed=episodes_seed, iteration=0)
        return time.perf_counter() - start

    start_ray(num_workers=2)
    times = {"local": [], "ray_1": [], "ray_2": []}
    for _ in range(rounds):
        local = LocalPool()
        times["local"].append(iteration_time(local))
        local.close()
        for workers in (1, 2):
            pool = RayPool(workers)
            times[f"ray_{workers}"].append(iteration_time(pool))
            pool.close()

    policy = GRUPolicy(params, Normalizer(stats))
    observation = np.zeros(43, dtype=np.float32)
    calls = 5000
    policy_step_us = 1e6 * timeit.timeit(lambda: policy.act(observation), number=calls) / calls
    one, two, local_time = (statistics.median(times[k]) for k in ("ray_1", "ray_2", "local"))
    bare_scaling = statistics.median(bare_process_scaling(params, stats, episodes=bare_episodes) for _ in range(rounds))
    return {
        "iteration_s_1_worker": round(one, 3),
        "iteration_s_2_workers": round(two, 3),
        "speedup": round(one / two, 3),
        "iteration_s_in_process": round(local_time, 3),
        "ray_overhead": round(one / local_time, 3),
        "bare_two_process_scaling": round(bare_scaling, 3),
        "policy_step_us": round(policy_step_us, 2),
        "directions": directions,
        "episodes_per_iteration": 2 * directions,
        "policy": policy_name,
        "rounds": rounds,
    }


# The pre-trained policy's acceptance conditions (docs/benchmarks.md), each over ``episodes`` seeds on flat ground
# with the heading loop on.
POLICY_CONDITIONS = {
    "flat": {},
    "random_pushes": {"pushes": True},
    "strong_push": {"push_force": 4000.0, "push_time": 3.5},
}
# Constant yaw-rate commands (rad/s, heading loop off) whose tracking the bench measures.
TRACKED_RATES = (-0.5, -0.25, 0.0, 0.25, 0.5)


def policy_goals() -> dict:
    """The thresholds a policy is checked against (runs/policy_goals.json, shipped with the package)."""
    return json.loads(resources.files("poet_runs").joinpath("policy_goals.json").read_text())


def bench_policy(policy_path, *, episodes: int = 10, seed: int = 0, heading_gain: float | None = None) -> dict:
    """Flat walking, random pushes and the thesis's strong push for one policy file, and yaw-rate tracking.

    Episodes use seeds ``seed`` .. ``seed + episodes - 1`` and foot friction
    U(0.4, 0.8), with the heading loop on (``heading_gain``, None = the
    default gain).  ``tracking`` runs the same seeds at each constant command
    of ``TRACKED_RATES`` with the loop off: per rate the mean and the mean
    absolute error of (mean yaw rate after the first second - command), and
    at 0 the policy's own drift (its final heading error without the loop).
    ``goals_met`` checks the report against ``policy_goals()`` (runs/policy_goals.json says what each is).
    Choose a policy on other seeds than the ones it is reported on.
    """
    from envs.commands import HEADING_GAIN
    from poet.commands.evaluate import evaluate_policy_file

    gain = HEADING_GAIN if heading_gain is None else heading_gain
    flat = [{"name": "flat", "encoding": list(FLAT), "seed": 0}]
    report = {"policy": str(policy_path), "seeds": [seed, seed + episodes - 1], "heading_gain": gain}
    for name, options in POLICY_CONDITIONS.items():
        evaluation = evaluate_policy_file(policy_path, flat, episodes=episodes, seed=seed, heading_gain=gain, **options)
        summary = evaluation["summary"]
        report[name] = {key: summary[key] for key in ("mean_distance_m", "falls", "episodes", "median_abs_heading_deg",
                                                      "max_abs_heading_deg")}
        if name == "strong_push":  # how far the kick turned it, against where it ended (it should turn back)
            report[name]["median_peak_abs_heading_deg"] = round(
                float(np.median([row["max_abs_heading_deg"] for row in evaluation["episodes"]])), 2)
            standing = [row["final_heading_deg"] for row in evaluation["episodes"] if not row["fell"]]
            report[name]["median_final_abs_heading_deg_standing"] = (
                round(float(np.median(np.abs(standing))), 2) if standing else None)
    tracking = {}
    for rate in TRACKED_RATES:
        rows = evaluate_policy_file(policy_path, flat, episodes=episodes, seed=seed, heading_gain=0.0,
                                    yaw_rate=rate)["episodes"]
        errors = np.array([row["mean_yaw_rate"] - rate for row in rows])
        tracking[f"{rate:+.2f}"] = {"mean_yaw_rate": round(float(np.mean([row["mean_yaw_rate"] for row in rows])), 4),
                                    "mean_abs_error": round(float(np.mean(np.abs(errors))), 4),
                                    "falls": int(sum(row["fell"] for row in rows)),
                                    "mean_distance_m": round(float(np.mean([row["distance_m"] for row in rows])), 4)}
        if rate == 0.0:  # the policy's own drift, without the loop
            tracking[f"{rate:+.2f}"].update(
                median_abs_heading_deg=round(float(np.median([abs(r["final_heading_deg"]) for r in rows])), 2))
    report["tracking"] = tracking
    strong, goals = report["strong_push"], policy_goals()
    report["goals_met"] = {
        "flat_distance": report["flat"]["mean_distance_m"] >= goals["flat_distance_m"],
        "flat_no_fall": report["flat"]["falls"] == 0,
        "random_pushes_no_fall": report["random_pushes"]["falls"] == 0,
        "strong_push_survival": episodes - strong["falls"] >= goals["strong_push_survival"] * episodes,
        "strong_push_turns_back": strong["median_final_abs_heading_deg_standing"] is not None
        and strong["median_final_abs_heading_deg_standing"] <= goals["turn_back_deg"],
        "flat_heading": report["flat"]["median_abs_heading_deg"] <= goals["flat_median_heading_deg"]
        and report["flat"]["max_abs_heading_deg"] <= goals["flat_max_heading_deg"],
        "yaw_rate_tracking": all(tracking[f"{rate:+.2f}"]["mean_abs_error"] <= goals["tracking_error"]
                                 for rate in goals["tracking_rates"]),
    }
    return report


class GaitRecorder:
    """Collects base pitch and roll and the feet's heights above the ground after every step (a ``run_episode`` observer)."""

    def __init__(self):
        self.pitch, self.roll, self.foot_heights, self.power = [], [], [], []

    def __call__(self, env, info) -> None:
        from envs.a1 import FOOT_CONTACT_RADIUS

        self.power.append(info.get("power_w", float("nan")))
        client = env.client
        roll, pitch, _ = client.getEulerFromQuaternion(client.getBasePositionAndOrientation(env.robot)[1])
        self.roll.append(roll)
        self.pitch.append(pitch)
        heights = []
        for toe in env.toe_ids:
            x, y, z = client.getLinkState(env.robot, toe)[0]
            heights.append(z - FOOT_CONTACT_RADIUS - float(env.terrain_height(x, y)))
        self.foot_heights.append(heights)


def bench_gait(policy_path, *, episodes: int = 5, seed: int = 0, skip_s: float = 1.0) -> dict:
    """What the gait looks like on flat ground, in numbers (after the first ``skip_s`` seconds).

    ``pitch_std_deg`` and ``max_abs_pitch_deg``/``max_abs_roll_deg`` say how
    much the base rocks; per foot (FR, FL, RR, RL), ``air_share`` is the share
    of time it is more than 2 cm above the ground and ``apex_m`` the median,
    over 0.8 s gait cycles, of its highest point: a trot lifts each foot
    about half the time; a shuffle keeps them near the ground.
    ``mean_power_w`` is the joints' mechanical power (sum of |torque x joint
    velocity|), ``speed_m_s`` the distance over the episode's time, and
    ``cost_of_transport`` power / (mass x g x speed), all over the whole episode.
    """
    from envs import A1TerrainEnv
    from envs.a1 import POLICY_HZ
    from poet.learner.rollout import run_episode
    from policies import GRUPolicy, Normalizer, env_settings_of, load_policy

    params, stats, metadata = load_policy(policy_path)
    policy = GRUPolicy(params, Normalizer(stats), env_settings=env_settings_of(metadata))
    env = A1TerrainEnv(randomize_friction=True)
    skip, cycle = int(skip_s * POLICY_HZ), int(0.8 * POLICY_HZ)
    pitch_std, max_pitch, max_roll, air, apex, power, speed = [], [], [], [], [], [], []
    try:
        mass = sum(env.client.getDynamicsInfo(env.robot, link)[0] for link in range(-1, env.client.getNumJoints(env.robot)))
        for index in range(episodes):
            recorder = GaitRecorder()
            result = run_episode(env, policy, seed=seed + index, observer=recorder)
            power.append(float(np.mean(recorder.power)))
            speed.append(result.distance / (result.steps / POLICY_HZ))
            pitch = np.degrees(recorder.pitch[skip:])
            heights = np.array(recorder.foot_heights[skip:])
            if len(pitch) < cycle:  # fell in the first second: nothing to measure
                continue
            pitch_std.append(pitch.std())
            max_pitch.append(np.abs(pitch).max())
            max_roll.append(np.degrees(np.abs(recorder.roll[skip:])).max())
            air.append((heights > 0.02).mean(axis=0))
            apex.append(np.median([heights[i:i + cycle].max(axis=0) for i in range(0, len(heights) - cycle + 1, cycle)],
                                  axis=0))
    finally:
        env.close()
    return {
        "policy": str(policy_path), "episodes_measured": len(pitch_std),
        "pitch_std_deg": round(float(np.mean(pitch_std)), 2),
        "max_abs_pitch_deg": round(float(np.mean(max_pitch)), 2),
        "max_abs_roll_deg": round(float(np.mean(max_roll)), 2),
        "air_share": [round(float(v), 3) for v in np.mean(air, axis=0)],
        "apex_m": [round(float(v), 4) for v in np.mean(apex, axis=0)],
        "mean_power_w": round(float(np.mean(power)), 2),
        "speed_m_s": round(float(np.mean(speed)), 3),
        "cost_of_transport": round(float(np.mean(power) / (mass * 9.81 * max(np.mean(speed), 1e-6))), 3),
        "mass_kg": round(float(mass), 3),
    }


def bench_curriculum(*, pairs: int = 8, workers: int | None = None, seed: int = 0) -> dict:
    """One ``open-poet`` iteration with ``pairs`` pairs (mutation, criterion, optimisation, transfers).

    The pairs are the pre-trained agent on ``pairs`` grid cells of middle
    difficulty (as a run is after its first admissions), at the ``quick``
    budget's scale with transfers in every iteration.  Two iterations run:
    the first with the workers' terrain caches cold (``first_*``), the
    second, reported, as iterations of a run go on.  ``episode_share`` is
    the workers' time in episodes over their wall time during the
    iteration; ``terrain_switch_share`` their time in terrain changes
    (generation on a cache miss, and swaps) over their time in episodes.
    """
    from poet.curricula.engine.loop import CurriculumRun
    from poet.curricula.parts.archive import Archive
    from poet.curricula.parts.population import Member, Population
    from poet.curricula.parts.sources import load_grid
    from poet.curricula.teachers.open_poet import OpenPoet, State
    from poet.learner.workers import make_pool

    cells = [c for c in load_grid() if c["level"] in (3, 4)][:pairs]
    with tempfile.TemporaryDirectory() as folder:
        run = CurriculumRun(OpenPoet, folder, budget="quick", seed=seed,
                            config_overrides={"population": len(cells), "transfer_every": 1})
        pool = make_pool(workers=workers)
        try:
            budget = Budget(run.config.budget_env_steps)
            school = run.school(pool, budget, Archive())
            teacher = OpenPoet(school, run.settings)
            teacher.state = State(Population(len(cells)), next_agent=len(cells))
            for index, cell in enumerate(cells):
                env = school.make_env(cell["encoding"], name=cell["name"])
                school.archive.add(env)
                teacher.state.pairs.add(Member(env.id, school.init_agent(f"agent_{index:03d}")))
            measured = []
            for iteration in range(2):  # the first with cold terrain caches, the second as a run goes on
                pool.reset_timings()
                before, archived = budget.charged, len(school.archive)
                start = time.perf_counter()
                school.iteration = iteration
                lesson = teacher.ask(run.rng(iteration))
                report = teacher.tell(lesson, school.train(lesson))
                school.archive.release_unadded()
                elapsed = time.perf_counter() - start
                row = {"envs_admitted": len(school.archive) - archived, "agents_replaced": report.agents_replaced}
                measured.append((elapsed, pool.timings(), budget.charged - before, row))
        finally:
            pool.close()

    def shares(elapsed, timings):
        episode_s = sum(t["episode_s"] for t in timings)
        return (round(episode_s / (elapsed * len(timings)), 3),
                round(sum(t["terrain_switch_s"] for t in timings) / episode_s, 4))

    (cold_s, cold_timings, _, _), (elapsed, timings, steps, row) = measured
    episode_share, switch_share = shares(elapsed, timings)
    cold_episode_share, cold_switch_share = shares(cold_s, cold_timings)
    return {
        "pairs": len(cells), "workers": len(timings), "iteration_s": round(elapsed, 2), "env_steps": steps,
        "episode_share": episode_share, "terrain_switch_share": switch_share,
        "first_iteration_s": round(cold_s, 2), "first_episode_share": cold_episode_share,
        "first_terrain_switch_share": cold_switch_share, "envs_admitted": row["envs_admitted"], "agents_replaced": row["agents_replaced"],
    }


def bench_grid(*, policy_path=None, episodes: int = 4, workers: int | None = None, seed: int = 0,
               grid_file=None, config_overrides: dict | None = None) -> dict:
    """A policy (default: the shipped pre-trained one) on every grid cell and on flat ground.

    Per cell: the curricula's score (the mean optimised objective over
    ``episodes`` fixed evaluation episodes on the cell's 4 terrain seeds),
    mean distance and falls.  What the minimal criterion's bounds and the
    grid's levels are calibrated from (docs/curricula.md).  ``config_overrides``
    (a curriculum config's keys) change the score, e.g. ``{"reward": "energy"}``.
    """
    from poet.curricula.engine.loop import CurriculumRun
    from poet.curricula.engine.scoring import score_agents
    from poet.curricula.parts.environment import Environment
    from poet.curricula.teachers.specialists import Specialists
    from poet.learner.workers import make_pool

    with tempfile.TemporaryDirectory() as folder:
        overrides = {**(config_overrides or {}), **({"grid_file": str(grid_file)} if grid_file else {})}
        run = CurriculumRun(Specialists, folder, budget="quick", seed=seed, init_policy=policy_path,
                            config_overrides=overrides)
    cells = [{"name": "flat", "type": "flat", "level": 0, "encoding": (0.0,) * 8}] + run.grid
    envs = [Environment.make(index, cell["encoding"], run_seed=seed) for index, cell in enumerate(cells)]
    pool = make_pool(workers=workers)
    try:
        policy = run.school(pool, None, None).init_agent("policy")
        table = score_agents(pool, [policy], envs, episodes=episodes, run_seed=seed, purpose=1,
                             settings=run.config.evaluation_settings(), shaping=run.config.shaping())
    finally:
        pool.close()
    rows = [{"name": cell["name"], "type": cell["type"], "level": cell["level"],
             "score": round(float(table.score[0, i]), 2), "distance_m": round(float(table.distance[0, i]), 3),
             "falls": int(round(table.fell[0, i] * episodes))} for i, cell in enumerate(cells)]
    return {"policy": run.init_metadata["path"], "episodes_per_cell": episodes, "cells": rows}
