"""The one rollout function: training, evaluation, the minimal criterion and the test set all call it."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from envs.a1 import POLICY_HZ
from envs.observation import ACTION_SIZE, OBSERVATION_SLICES, observation_size


class ZeroPolicy:
    """The zero action: the trajectory generators alone (stepping in place)."""

    def reset(self) -> None:
        pass

    def act(self, observation: np.ndarray) -> np.ndarray:
        return np.zeros(ACTION_SIZE)


@dataclasses.dataclass(frozen=True)
class Shaping:
    """What training optimises on top of the env reward; all zero means the env reward itself.

    objective = reward + ``reward_shift`` * steps - ``fall_penalty`` (if it
    fell) + ``progress_weight`` * min(distance along x, ``progress_cap``)
    - ``tilt_weight`` * sum over steps of (roll^2 + pitch^2) (rad^2), to
    discourage a gait that lunges with large pitch swings, - ``heading_weight``
    * sum over steps of (1 - cos e), e the heading error (yaw minus target
    heading), to keep the robot on its course: about e^2 / 2 for small
    errors, at most 2 per step (facing backwards).  The distance is measured
    along the target heading, so an arc already earns less progress, but
    only while the progress is below its cap.  + ``tracking_weight`` * sum
    over steps of max(0, 1 - |e| / pi), e the heading error unwrapped (the
    commanded heading turns with a constant yaw-rate command, so this scores
    yaw-rate tracking too): a bonus linear in |e|, so that small errors still
    count, and earned per step, so that a fall forfeits the rest of it.
    """

    fall_penalty: float = 0.0
    reward_shift: float = 0.0
    progress_weight: float = 0.0
    progress_cap: float = float("inf")
    tilt_weight: float = 0.0
    heading_weight: float = 0.0
    tracking_weight: float = 0.0

    def objective(self, reward: float, *, steps: int, fell: bool, distance: float, tilt: float,
                  heading_cost: float = 0.0, tracking: float = 0.0) -> float:
        """``tilt``: sum over the episode's steps of roll^2 + pitch^2; ``heading_cost``: of 1 - cos(heading error);
        ``tracking``: of max(0, 1 - |unwrapped heading error| / pi)."""
        value = reward + self.reward_shift * steps - (self.fall_penalty if fell else 0.0)
        value += self.progress_weight * min(distance, self.progress_cap) + self.tracking_weight * tracking
        return value - self.tilt_weight * tilt - self.heading_weight * heading_cost


NO_SHAPING = Shaping()

TRACKING_SKIP_S = 1.0
TRACKING_SKIP_STEPS = int(TRACKING_SKIP_S * POLICY_HZ)
_ROLL = OBSERVATION_SLICES["roll"].start
_PITCH = OBSERVATION_SLICES["pitch"].start


@dataclasses.dataclass
class EpisodeResult:
    """What one episode did.

    ``reward`` is the env's reward summed over the episode (the thesis reward
    by default) and ``reward_parts`` its named terms; ``objective`` is what
    training optimises: ``reward`` plus the shaping terms (a per-step shift,
    a fall penalty, a progress bonus, tilt and heading costs), equal to
    ``reward`` without shaping.  ``final_heading_deg`` is the heading error
    (yaw minus target heading, signed, degrees) at the episode's end and
    ``heading_cost`` the sum over steps of 1 - cos(heading error);
    ``max_abs_heading_deg`` the largest |heading error| after any step.
    ``mean_yaw_rate`` (rad/s) is the base's yaw change over the episode after
    its first ``TRACKING_SKIP_S`` seconds (the start from standing) divided by
    that time, ``mean_yaw_rate_command`` the mean command over the same steps:
    their difference is how well a constant command was tracked.
    ``observations`` (steps + 1, 43 or 47) is kept only when asked for.
    """

    seed: int
    reward: float
    objective: float
    distance: float
    fell: bool
    steps: int
    reward_parts: dict
    foot_friction: float
    kicked: bool = False  # the strong push came in this episode
    final_heading_deg: float = 0.0
    max_abs_heading_deg: float = 0.0
    heading_cost: float = 0.0
    mean_yaw_rate: float = 0.0
    mean_yaw_rate_command: float = 0.0
    observations: np.ndarray | None = None

    def to_dict(self) -> dict:
        summary = dataclasses.asdict(self)
        summary.pop("observations")
        return summary


def run_episode(
    env,
    policy,
    *,
    seed: int,
    options: dict | None = None,
    shaping: Shaping = NO_SHAPING,
    keep_observations: bool = False,
    frames_dir=None,
    frame_every: int = 6,
    observer=None,
) -> EpisodeResult:
    """Run one episode of ``policy`` (with ``reset()`` and ``act(obs) -> action``) in ``env``.

    ``shaping`` turns the env reward into the optimised objective (see
    ``Shaping``); ``reward`` is always the env reward.  ``observer(env, info)``,
    if given, is called after every step (to measure the gait, for example).  With ``frames_dir``,
    writes every ``frame_every``-th frame there as ``frame_NNNN.png``.  A policy with an
    ``observation_size`` (a ``GRUPolicy``: 43, or 47 with foot contacts) switches the env's ``foot_contacts``
    to give it what it reads, and applies its ``env_settings`` (a policy file's controller: the stance), so
    that no caller can pair a policy with the wrong observation or controller.
    """
    wanted = getattr(policy, "observation_size", None)
    if wanted is not None and env.observation_space.shape != (wanted,):
        env.configure(foot_contacts=wanted == observation_size(True))
    if getattr(policy, "env_settings", None):
        env.configure(**policy.env_settings)
    observation, info = env.reset(seed=seed, options=options)
    policy.reset()
    total, tilt, heading_cost, max_heading, parts = 0.0, 0.0, 0.0, 0.0, {}
    yaws, commands, tracking = [info["yaw"]], [], 0.0
    observations = [observation] if keep_observations else None
    if frames_dir is not None:
        frames_dir = Path(frames_dir)
        frames_dir.mkdir(parents=True, exist_ok=True)
        _save_frame(env, frames_dir, 0)
    while True:
        action = policy.act(observation)
        observation, reward, terminated, truncated, info = env.step(action)
        total += reward
        tilt += float(observation[_ROLL]) ** 2 + float(observation[_PITCH]) ** 2
        heading_cost += 1.0 - math.cos(info["heading_error"])
        max_heading = max(max_heading, abs(info["heading_error"]))
        yaws.append(info["yaw"])
        tracking += max(0.0, 1.0 - abs(info["unwrapped_heading_error"]) / math.pi)
        commands.append(info["yaw_rate_command"])
        for name, value in info["reward_parts"].items():
            parts[name] = parts.get(name, 0.0) + value
        if keep_observations:
            observations.append(observation)
        if observer is not None:
            observer(env, info)
        if frames_dir is not None and (info["steps"] % frame_every == 0 or terminated or truncated):
            _save_frame(env, frames_dir, info["steps"])
        if terminated or truncated:
            break
    fell = bool(info["fell"])
    skip = TRACKING_SKIP_STEPS if len(commands) > 2 * TRACKING_SKIP_STEPS else 0
    duration = max(1, len(commands) - skip) * env.dt
    objective = shaping.objective(total, steps=int(info["steps"]), fell=fell, distance=float(info["distance"]), tilt=tilt,
                                  heading_cost=heading_cost, tracking=tracking)
    return EpisodeResult(
        seed=int(seed),
        reward=float(total),
        objective=float(objective),
        distance=float(info["distance"]),
        fell=fell,
        steps=int(info["steps"]),
        reward_parts=parts,
        foot_friction=float(info["foot_friction"]),
        kicked=bool(info["kicked"]),
        final_heading_deg=math.degrees(info["heading_error"]),
        max_abs_heading_deg=math.degrees(max_heading),
        heading_cost=heading_cost,
        mean_yaw_rate=float((yaws[-1] - yaws[skip]) / duration),
        mean_yaw_rate_command=float(np.mean(commands[skip:])) if commands else 0.0,
        observations=np.array(observations) if keep_observations else None,
    )


def _save_frame(env, frames_dir: Path, step: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.imsave(frames_dir / f"frame_{step:04d}.png", env.render())
