"""What a run's records say of its test episodes: the columns of ``test.csv``, the one success rule (no fall and
at least ``SUCCESS_DISTANCE_M`` in the 7-s episode), a run's answer per terrain when a population answers
(``answers``), and the summaries a run prints and logs.  Below the engine, which writes these rows, and the
analysis, which reads them."""

from __future__ import annotations

import dataclasses

import numpy as np

from poet.records.config import ConfigError

SUCCESS_DISTANCE_M = 1.0  # m in the 7-s episode, without a fall


def success(distance_m, fell):
    """1.0 for an episode that did not fall and walked at least ``SUCCESS_DISTANCE_M``, else 0.0 (arrays too)."""
    return ((np.asarray(fell) == 0) & (np.asarray(distance_m, dtype=np.float64) >= SUCCESS_DISTANCE_M)).astype(np.float64)


TEST_COLUMNS = ("iteration", "env_steps", "agent", "terrain", "terrain_seed", "episode", "reward", "distance_m",
                "fell", "final_heading_deg", "test_set", "at_budget")


def test_summary(rows, *, iteration: int, episodes_per_terrain: int) -> dict:
    """The run's test score from one test's ``test.csv`` rows (``TEST_COLUMNS`` order).

    The same answer as ``poet plot compare`` (``answers``): one
    agent answers for itself; a population answers each test episode with the
    agent best on the episodes sharing neither its terrain seed nor its
    episode index, so that the number a run prints is not the best of many
    noisy means.  Returns the mean distance over terrains and the falls
    among the answering episodes (``episodes_per_terrain`` per terrain).
    """
    import pandas as pd

    answer = answers(pd.DataFrame(rows, columns=list(TEST_COLUMNS)))
    return {"iteration": iteration, "distance": float(answer["distance_m"].mean()),
            "falls": int(round(float(answer["fell"].sum()) * episodes_per_terrain))}


def answers(test):
    """Per (iteration, env_steps, terrain): the reward, distance and fall share of the run's answer there.

    A single agent answers for itself.  In a population, picking the agent
    with the best test score and reporting that same score would reward
    luck (the best of 32 noisy means is high even if all are equal), so each
    test episode (a terrain seed and an episode index) is answered by the
    agent that did best on the episodes that share neither its terrain seed
    nor its episode index, and the answers are averaged (cross-fitting).
    Both are excluded because the test reuses an episode seed on every
    terrain seed, and a terrain without randomness (plain stairs) gives the
    same height map on every seed: there the episode on the next seed is a
    copy, not a held-out one.  With too few episodes to exclude both, only
    the terrain seed (then only the episode index) is excluded; with one
    episode the best agent's own score is used (optimistic for
    populations).  A run's ``metrics.csv`` columns ``test_distance_m`` and
    ``test_falls`` are this answer too (``test_summary``).
    """
    import pandas as pd

    columns = [c for c in ("reward", "distance_m", "fell", "success") if c in test]
    out = []
    for (iteration, steps, terrain), group in test.groupby(["iteration", "env_steps", "terrain"], sort=False):
        if group["agent"].nunique() == 1:
            values = group[columns].mean()
        else:
            parts = []
            for (seed, episode), held in group.groupby(["terrain_seed", "episode"], sort=True):
                other_seed, other_episode = group["terrain_seed"] != seed, group["episode"] != episode
                for mask in (other_seed & other_episode, other_seed, other_episode, group["agent"].notna()):
                    if mask.any():
                        break
                chosen = group[mask].groupby("agent")["distance_m"].mean().idxmax()
                parts.append(held[held["agent"] == chosen][columns].mean())
            values = pd.concat(parts, axis=1).mean(axis=1)
        out.append({"iteration": iteration, "env_steps": steps, "terrain": terrain, **values.to_dict()})
    return pd.DataFrame(out)


def test_scalars(rows, *, prefix: str = "test") -> dict:
    """One test's numbers per test set, as the run's answers (``answers``) give them:
    ``{prefix}/{test set}/distance_m``, ``/success`` and ``/falls`` (the share of answering episodes that fell)."""
    import pandas as pd

    test = pd.DataFrame(rows, columns=list(TEST_COLUMNS))
    for column in ("iteration", "env_steps", "terrain_seed", "episode", "distance_m", "fell", "reward"):
        test[column] = pd.to_numeric(test[column])  # rows read back from test.csv are strings
    test["success"] = success(test["distance_m"], test["fell"])
    out = {}
    for test_set, own in test.groupby("test_set", sort=False):
        answer = answers(own)
        out.update({f"{prefix}/{test_set}/distance_m": float(answer["distance_m"].mean()),
                    f"{prefix}/{test_set}/success": float(answer["success"].mean()),
                    f"{prefix}/{test_set}/falls": float(answer["fell"].mean())})
    return out


@dataclasses.dataclass(frozen=True)
class FinalTestSettings:
    handmade_seeds: int = 8  # terrain seeds per hand-made terrain
    broad_seeds: int = 2  # terrain seeds per broad terrain
    episodes: int = 2  # episodes per terrain seed
    hard_seeds: int = 3  # terrain seeds per terrain of the hard set; 0 leaves it out

    def __post_init__(self):
        for key, value in dataclasses.asdict(self).items():
            least = 0 if key == "hard_seeds" else 1
            if int(value) < least:
                raise ConfigError(f"{key.replace('_', '-')} must be at least {least}, got {value}")


def settings_of(rows) -> FinalTestSettings:
    """The settings a final test's rows (a DataFrame with ``TEST_COLUMNS``) were taken with; ValueError or
    KeyError if they do not say."""
    seeds = rows.groupby(["test_set", "terrain"])["terrain_seed"].nunique().groupby("test_set").max()
    return FinalTestSettings(handmade_seeds=int(seeds.get("handmade", 0)), broad_seeds=int(seeds.get("broad", 0)),
                             episodes=int(rows["episode"].max()) + 1, hard_seeds=int(seeds.get("hard", 0)))
