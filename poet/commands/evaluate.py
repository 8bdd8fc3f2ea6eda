"""Evaluating a policy file without learning (``poet evaluate``)."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from envs import A1TerrainEnv
from envs.commands import HEADING_GAIN
from poet.learner.rollout import run_episode
from poet.records.config import ConfigError
from policies.files import env_settings_of, load_policy
from policies.network import GRUPolicy
from policies.normalizer import Normalizer


def heading_summary(final_heading_deg) -> dict:
    """Median and max of |final heading error| (degrees) over episodes."""
    magnitudes = np.abs(np.asarray(final_heading_deg, dtype=np.float64))
    return {"median_abs_heading_deg": round(float(np.median(magnitudes)), 2),
            "max_abs_heading_deg": round(float(magnitudes.max()), 2)}


def evaluate_policy_file(
    policy_path,
    terrains: list[dict],
    *,
    episodes: int = 10,
    seed: int = 0,
    pushes: bool = False,
    push_force: float | None = None,
    push_time: float | None = None,
    friction: float | None = None,
    payload: float = 0.0,
    terrain_seeds: int = 1,
    heading_gain: float | None = None,
    yaw_rate: float = 0.0,
    frames_dir=None,
) -> dict:
    """Run ``episodes`` episodes on each terrain (dicts with name, encoding, seed).

    Foot friction is drawn from U(0.4, 0.8) per episode unless ``friction``
    is given.  The heading loop holds the heading along +x with
    ``heading_gain`` (None = ``envs.commands.HEADING_GAIN``); with
    ``heading_gain`` 0 the yaw-rate command is the constant ``yaw_rate``
    (rad/s) and the heading error is measured against the turning path.
    With ``terrain_seeds`` K > 1 each terrain is run on its own terrain
    seed and the K - 1 after it (one height map decides a lot), and
    its summary pools them.  The k-th terrain seed's episodes have the seeds
    ``seed + k * episodes`` onwards, so every episode is distinct even on a
    terrain without randomness (plain stairs), whose K maps are the same.
    Returns ``{"episodes": [...], "summary": {...}}``.
    """
    heading_gain = HEADING_GAIN if heading_gain is None else heading_gain
    if heading_gain > 0 and yaw_rate != 0:
        raise ConfigError("a constant yaw-rate command needs the heading loop off (heading gain 0)")
    params, stats, metadata = load_policy(policy_path)
    policy = GRUPolicy(params, Normalizer(stats), env_settings=env_settings_of(metadata))
    env = A1TerrainEnv(
        random_pushes=pushes,
        randomize_friction=friction is None,
        foot_friction=friction if friction is not None else 0.7,
        push_force=push_force,
        push_time=push_time,
        payload=payload,
        heading_gain=heading_gain,
        yaw_rate_command=yaw_rate,
    )
    if terrain_seeds < 1:
        raise ConfigError("terrain_seeds must be at least 1")
    rows = []
    try:
        for base, k in itertools.product(terrains, range(terrain_seeds)):
            terrain = dict(base, seed=base["seed"] + k)
            for index in range(episodes):
                episode_seed = seed + k * episodes + index
                frames = None
                if frames_dir is not None:
                    frames = Path(frames_dir) / f"{terrain['name']}_terrain{terrain['seed']}_seed{episode_seed}"
                result = run_episode(
                    env, policy, seed=episode_seed,
                    options={"encoding": terrain["encoding"], "terrain_seed": terrain["seed"]},
                    frames_dir=frames,
                )
                rows.append({
                    "terrain": terrain["name"], "terrain_seed": terrain["seed"], "seed": episode_seed, "distance_m": round(result.distance, 4),
                    "fell": result.fell, "steps": result.steps, "reward": round(result.reward, 4),
                    "foot_friction": round(result.foot_friction, 4),
                    "final_heading_deg": round(result.final_heading_deg, 2),
                    "max_abs_heading_deg": round(result.max_abs_heading_deg, 2),
                    "mean_yaw_rate": round(result.mean_yaw_rate, 4),
                    "mean_yaw_rate_command": round(result.mean_yaw_rate_command, 4),
                })
    finally:
        env.close()
    summary = {
        "mean_distance_m": round(float(np.mean([r["distance_m"] for r in rows])), 4),
        "falls": int(sum(r["fell"] for r in rows)),
        "episodes": len(rows),
        "mean_reward": round(float(np.mean([r["reward"] for r in rows])), 4),
        **heading_summary([r["final_heading_deg"] for r in rows]),
        "mean_abs_yaw_rate_error": round(float(np.mean([abs(r["mean_yaw_rate"] - r["mean_yaw_rate_command"])
                                                         for r in rows])), 4),
        "heading_gain": heading_gain,
        "yaw_rate_command": yaw_rate,
    }
    if len(terrains) > 1:
        summary["per_terrain"] = {
            t["name"]: {
                "mean_distance_m": round(float(np.mean([r["distance_m"] for r in rows if r["terrain"] == t["name"]])), 4),
                "falls": int(sum(r["fell"] for r in rows if r["terrain"] == t["name"])),
                "mean_reward": round(float(np.mean([r["reward"] for r in rows if r["terrain"] == t["name"]])), 4),
                **heading_summary([r["final_heading_deg"] for r in rows if r["terrain"] == t["name"]]),
            }
            for t in terrains
        }
    return {"policy": str(policy_path), "policy_iteration": metadata.get("iteration"), "episodes": rows, "summary": summary}
