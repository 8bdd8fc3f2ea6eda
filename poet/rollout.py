"""The one rollout function: training, evaluation, the minimal criterion and the test set all call it."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from envs.observation import ACTION_SIZE


class ZeroPolicy:
    """The zero action: the trajectory generators alone (stepping in place)."""

    def reset(self) -> None:
        pass

    def act(self, observation: np.ndarray) -> np.ndarray:
        return np.zeros(ACTION_SIZE)


@dataclasses.dataclass
class EpisodeResult:
    """What one episode did.  ``reward_parts`` sums each named reward term over the episode."""

    seed: int
    reward: float
    distance: float
    fell: bool
    steps: int
    reward_parts: dict
    foot_friction: float

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def run_episode(env, policy, *, seed: int, options: dict | None = None, frames_dir=None, frame_every: int = 6):
    """Run one episode of ``policy`` (with ``reset()`` and ``act(obs) -> action``) in ``env``.

    Returns an ``EpisodeResult``.  With ``frames_dir``, writes every
    ``frame_every``-th frame there as ``frame_NNNN.png``.
    """
    observation, info = env.reset(seed=seed, options=options)
    policy.reset()
    total, parts = 0.0, {}
    if frames_dir is not None:
        frames_dir = Path(frames_dir)
        frames_dir.mkdir(parents=True, exist_ok=True)
        _save_frame(env, frames_dir, 0)
    while True:
        action = policy.act(observation)
        observation, reward, terminated, truncated, info = env.step(action)
        total += reward
        for name, value in info["reward_parts"].items():
            parts[name] = parts.get(name, 0.0) + value
        if frames_dir is not None and (info["steps"] % frame_every == 0 or terminated or truncated):
            _save_frame(env, frames_dir, info["steps"])
        if terminated or truncated:
            break
    return EpisodeResult(
        seed=int(seed),
        reward=float(total),
        distance=float(info["distance"]),
        fell=bool(info["fell"]),
        steps=int(info["steps"]),
        reward_parts=parts,
        foot_friction=float(info["foot_friction"]),
    )


def _save_frame(env, frames_dir: Path, step: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.imsave(frames_dir / f"frame_{step:04d}.png", env.render())
