"""The robustness suite: survival and distance of policies against pushes, payload, friction and roughness.

The tests of the thesis and of ``quadruped-optimal-control-policies.txt``:

* ``push``: one push of the level's force (N, for one 240-Hz physics step,
  as the thesis's 4000-N kick) at a random time in [1, 6] s, in a random
  horizontal direction (world frame), on flat ground;
* ``payload``: the level's mass (kg) added to the base, on flat ground;
* ``friction``: the feet's friction coefficient fixed at the level, on flat
  ground (elsewhere it is drawn from U(0.4, 0.8) per episode);
* ``roughness``: one terrain type's main parameter (height or amplitude)
  at the level, its other parameter 0.5, every other type absent; one
  series per type.

Every (policy, test, level) runs the same ``episodes`` episodes (the same
seeds, push times and directions), so policies and levels differ only in
what is tested.  No random pushes besides the tested one.  Episodes go
through the training's rollout pool (Ray workers or in process); the
result does not depend on the worker count.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np

from poet.analysis.plots import _pyplot, _save
from poet.learner.ars import _settings_tuple
from poet.learner.workers import EpisodeSpec, PolicyBatch
from terrains import FLAT

ROUGHNESS_TYPES = {"mountains": 0, "steps": 2, "hills": 4, "stairs": 6}  # encoding index of the main parameter
DEFAULT_LEVELS = {
    "push": (0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0),
    "payload": (0.0, 2.0, 4.0, 6.0, 8.0),
    "friction": (0.2, 0.35, 0.5, 0.65, 0.8, 1.0),
    "roughness": (0.0, 0.2, 0.4, 0.6, 0.8, 1.0),
}
UNITS = {"push": "push force (N, one physics step)", "payload": "payload on the base (kg)",
         "friction": "foot friction coefficient", "roughness": "terrain parameter (0 = flat, 1 = the encoding's max)"}
ROW_COLUMNS = ("policy", "test", "variant", "level", "episode", "seed", "distance_m", "fell", "reward")


class RobustnessError(ValueError):
    """Bad suite input; the message is one line."""


def policy_labels(paths) -> list[str]:
    """A short distinct label per policy file: its name, with as many parent folders as it takes to tell apart.

    ``runs/a/agents/generalist.npz`` and ``runs/b/agents/generalist.npz``
    become ``a/agents/generalist`` and ``b/agents/generalist``.  The same
    file given twice is refused.
    """
    resolved = [Path(path).resolve() for path in paths]
    if len(set(resolved)) < len(resolved):
        twice = next(path for path, r in zip(paths, resolved) if resolved.count(r) > 1)
        raise RobustnessError(f"policy {twice} is given more than once")
    parts = [r.with_suffix("").parts for r in resolved]
    labels = []
    for own in parts:
        depth = 1
        while depth < len(own) and sum(other[-depth:] == own[-depth:] for other in parts) > 1:
            depth += 1
        labels.append("/".join(own[-depth:]))
    return labels


def check_levels(test: str, levels) -> tuple:
    """``levels`` as floats if the env accepts them for ``test``; RobustnessError (one line) if not."""
    if test not in DEFAULT_LEVELS:
        raise RobustnessError(f"unknown test {test!r}; choose from {', '.join(DEFAULT_LEVELS)}")
    try:
        values = tuple(float(v) for v in levels)
    except (TypeError, ValueError):
        raise RobustnessError(f"{test} levels must be numbers, got {levels!r}") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise RobustnessError(f"{test} levels must be finite numbers, got {list(levels)}")
    bounds = {"push": (0.0, 20000.0, "a force in N from 0 to 20000"), "payload": (0.0, 20.0, "a mass in kg from 0 to 20"),
              "friction": (1e-9, 5.0, "a friction coefficient above 0 and at most 5"),
              "roughness": (0.0, 1.0, "a terrain parameter in [0, 1]")}
    low, high, what = bounds[test]
    bad = [v for v in values if not low <= v <= high]
    if bad:
        raise RobustnessError(f"{test} level {bad[0]:g} is outside what the env accepts: give {what}")
    return values


@dataclasses.dataclass(frozen=True)
class Case:
    test: str
    variant: str
    level: float
    encoding: tuple
    settings: dict


def cases(levels: dict) -> list[Case]:
    """Every (test, variant, level) of the suite, in a fixed order."""
    out = []
    for test, values in levels.items():
        for level in values:
            if test == "roughness":
                for variant, index in ROUGHNESS_TYPES.items():
                    encoding = [0.0] * 8
                    encoding[index], encoding[index + 1] = level, 0.5 if level > 0 else 0.0
                    out.append(Case(test, variant, level, tuple(encoding), {}))
            elif test == "payload":
                out.append(Case(test, "", level, FLAT, {"payload": level}))
            elif test == "friction":
                out.append(Case(test, "", level, FLAT, {"randomize_friction": False, "foot_friction": level}))
            else:
                out.append(Case(test, "", level, FLAT, {}))
    return out


def episode_draws(seed: int, episodes: int) -> list[dict]:
    """Per episode: its seed, and the push's time (s) and direction; the same for every policy and level."""
    draws = []
    for episode in range(episodes):
        rng = np.random.default_rng([int(seed), episode, 0x5075])
        angle = float(rng.uniform(0.0, 2.0 * math.pi))
        draws.append({"seed": int(rng.integers(0, 2**31 - 1)), "push_time": float(rng.uniform(1.0, 6.0)),
                      "push_direction": (math.cos(angle), math.sin(angle), 0.0)})
    return draws


def run_suite(pool, policies: list[tuple[str, np.ndarray, object]], *, levels: dict, episodes: int = 10,
              seed: int = 0, env_settings: list[dict] | None = None) -> list[dict]:
    """Rows (dicts of ``ROW_COLUMNS``) of every policy ((label, params (9272,), stats)) on every case;
    ``env_settings``, one dict per policy, the controller each was trained with (``policies.env_settings_of``)."""
    draws = episode_draws(seed, episodes)
    base = {"random_pushes": False, "randomize_friction": True, "strong_push_probability": 0.0, "payload": 0.0,
            "start_yaw_range": 0.0, "push_force": None, "push_time": None}
    specs, labels = [], []
    for p, (label, _, _) in enumerate(policies):
        own = env_settings[p] if env_settings else {}
        for case in cases(levels):
            for episode, draw in enumerate(draws):
                settings = {**base, **own, **case.settings}
                if case.test == "push" and case.level > 0:
                    settings.update(push_force=case.level, push_time=draw["push_time"],
                                    push_direction=draw["push_direction"])
                specs.append(EpisodeSpec(policy=p, seed=draw["seed"], encoding=case.encoding, terrain_seed=seed,
                                         settings=_settings_tuple(settings)))
                labels.append((label, case, episode, draw["seed"]))
    batch = PolicyBatch(params=tuple(params for _, params, _ in policies), stats=tuple(stats for _, _, stats in policies))
    outcomes = pool.run(batch, specs)
    return [{"policy": label, "test": case.test, "variant": case.variant, "level": case.level, "episode": episode,
             "seed": episode_seed, "distance_m": round(outcome.distance, 4), "fell": int(outcome.fell),
             "reward": round(outcome.reward, 4)}
            for (label, case, episode, episode_seed), outcome in zip(labels, outcomes)]


def write_rows(rows: list[dict], path) -> Path:
    path = Path(path)
    temporary = path.with_name(f".{path.name}.tmp")
    with open(temporary, "w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=ROW_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    temporary.replace(path)
    return path


def summarise(rows: list[dict]):
    """Survival rate and mean distance per (policy, test, variant, level): a DataFrame."""
    import pandas as pd

    frame = pd.DataFrame(rows)
    summary = frame.groupby(["policy", "test", "variant", "level"], sort=False).agg(
        episodes=("fell", "size"), survival=("fell", lambda f: 1.0 - f.mean()), mean_distance_m=("distance_m", "mean"))
    return summary.reset_index()


def plot_test(summary, test: str, out_png) -> Path:
    """Survival (top) and mean distance (bottom) against the level, one line per policy (per type for roughness)."""
    plt = _pyplot()
    rows = summary[summary["test"] == test]
    variants = list(dict.fromkeys(rows["variant"]))
    figure, axes = plt.subplots(2, len(variants), figsize=(3.6 * len(variants) + 1.5, 5.5), squeeze=False,
                                sharex=True)
    for column, variant in enumerate(variants):
        for policy, own in rows[rows["variant"] == variant].groupby("policy", sort=False):
            axes[0, column].plot(own["level"], own["survival"], marker="o", label=policy)
            axes[1, column].plot(own["level"], own["mean_distance_m"], marker="o", label=policy)
        axes[0, column].set_title(variant or test, fontsize=10)
        axes[0, column].set_ylim(-0.05, 1.05)
        axes[1, column].set_xlabel(UNITS[test], fontsize=8)
        axes[1, column].set_ylim(bottom=min(0.0, float(rows["mean_distance_m"].min())))
        for axis in axes[:, column]:
            axis.grid(alpha=0.3)
    axes[0, 0].set_ylabel("survival rate")
    axes[1, 0].set_ylabel("mean distance (m in 7 s)")
    axes[0, 0].legend(fontsize=7)
    figure.suptitle(f"robustness: {test} ({int(rows['episodes'].iloc[0])} episodes per point)", fontsize=11)
    figure.tight_layout()
    return _save(figure, out_png)
