"""How much a level has to teach an ES learner: three scores from the rollouts ARS already runs on it.

PLR and ACCEL rank levels by positive value loss or MaxMC regret, which
need a critic.  ARS has no critic, but each step runs two rollouts per
direction, so every level it touches gets a handful of perturbed episodes
for free.  From them:

* ``learnability``: p (1 - p), with p the level's success rate (no fall and
  at least ``poet.records.scores.SUCCESS_DISTANCE_M``), highest at p = 1/2: a
  level the agent sometimes masters (Rutherford et al. 2024, "sampling for
  learnability");
* ``regret``: the best return ever seen on the level minus its mean return
  now (MaxMC, Jiang et al. 2021), with the ARS objective as the return;
* ``update_norm``: the size of the ARS update the level's directions make,
  step / (b sigma_R) |sum_k (r+_k - r-_k) delta_k| over its directions k,
  the ARS analogue of a gradient norm.

``LEVEL_SCORES`` names them for the teachers' ``level_score`` setting;
``level_numbers`` collects, per level, what the scores read from a lesson.
"""

from __future__ import annotations

import numpy as np

from poet.learner.ars import update_size  # noqa: F401 (a level score's arithmetic, named here for the teachers)
from poet.records.scores import SUCCESS_DISTANCE_M  # noqa: F401 (the threshold, named in the docs)
from poet.records.scores import success as episode_success  # the one success rule, the test sets' too

LEVEL_SCORES = ("learnability", "regret", "update_norm")


def success_rate(distances, fell) -> float:
    """The share of episodes (arrays (n,)) that did not fall and walked at least ``SUCCESS_DISTANCE_M``."""
    distances, fell = np.asarray(distances, dtype=np.float64), np.asarray(fell, dtype=bool)
    if distances.size == 0:
        raise ValueError("a success rate needs at least one episode")
    return float(np.mean(episode_success(distances, fell)))


def learnability(success: float) -> float:
    """p (1 - p) for a success rate p in [0, 1]."""
    if not 0.0 <= success <= 1.0:
        raise ValueError(f"a success rate is in [0, 1], got {success}")
    return float(success * (1.0 - success))


def regret(best_return: float, mean_return: float) -> float:
    """MaxMC regret: the best return ever seen on the level minus the mean return on it now (>= 0 when the best
    includes the current episodes)."""
    return float(best_return - mean_return)


def check_level_score(name: str) -> None:
    if name not in LEVEL_SCORES:
        raise ValueError(f"unknown level_score {name!r}; choose from {', '.join(LEVEL_SCORES)}")


def level_numbers(step_results) -> dict[int, dict]:
    """Per env id, over ``step_results`` (``StepResult``\\ s of one lesson, in order): ``returns`` (every
    rollout's objective), ``success`` (their success rate), ``episodes`` (how many) and ``update_norm`` (the
    mean over the steps of the level's share of the update).  Rollouts the strong push came in are left out:
    a kick mostly decides whether the robot falls, and the score is to read the terrain.  A level all of whose
    rollouts were kicked is left out, as one no direction reached."""
    out: dict[int, dict] = {}
    for result in step_results:
        for rollout in result.rollouts:
            if rollout.kicked:
                out.setdefault(rollout.env_id, {"returns": [], "distances": [], "fell": [], "norms": []})
                continue
            level = out.setdefault(rollout.env_id, {"returns": [], "distances": [], "fell": [], "norms": []})
            level["returns"].append(rollout.objective)
            level["distances"].append(rollout.distance)
            level["fell"].append(rollout.fell)
        for env_id, norm in result.env_update_norms.items():
            out.setdefault(env_id, {"returns": [], "distances": [], "fell": [], "norms": []})["norms"].append(norm)
    return {env_id: {"returns": level["returns"], "episodes": len(level["returns"]),
                     "success": success_rate(level["distances"], level["fell"]),
                     "update_norm": float(np.mean(level["norms"])) if level["norms"] else 0.0}
            for env_id, level in out.items() if level["returns"]}


def score_level(name: str, numbers: dict, best_return: float) -> float:
    """Level score ``name`` from one level's ``level_numbers`` entry and the best return seen on it before."""
    check_level_score(name)
    if name == "learnability":
        return learnability(numbers["success"])
    if name == "regret":
        return regret(max(best_return, max(numbers["returns"])), float(np.mean(numbers["returns"])))
    return float(numbers["update_norm"])
