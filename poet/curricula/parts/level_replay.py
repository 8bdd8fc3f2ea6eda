"""Prioritised level replay's buffer (Jiang et al. 2021): levels with scores and staleness, and who is replayed.

A level is an env of the archive with one terrain seed (an encoding and
the seed of its height map).  The replay distribution mixes a rank
prioritisation of the scores with staleness::

    P(l_i) = (1 - c) P_S(l_i) + c P_C(l_i),
    P_S(l_i) ~ (1 / rank(S_i)) ** (1 / T),      P_C(l_i) ~ clock - last_played_i

with T the temperature and c the staleness coefficient.  A new level
enters a full buffer only if its score is above the buffer's lowest,
which it then replaces.
"""

from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass
class Level:
    """A buffer entry: the env id, its score, the clock when it was last played, and the best return seen."""

    env_id: int
    score: float
    last_played: int
    best_return: float


def replay_distribution(scores, last_played, clock: int, *, temperature: float, staleness_coefficient: float):
    """(n,) replay probabilities of levels with ``scores`` (n,) last played at ``last_played`` (n,).

    Ranks count from 1 for the highest score; ties are ranked in buffer
    order.  Staleness is ``clock - last_played``; if every level is as fresh
    as the clock, the staleness part is uniform.
    """
    scores = np.asarray(scores, dtype=np.float64)
    if scores.size == 0:
        raise ValueError("an empty buffer has no replay distribution")
    order = np.argsort(-scores, kind="stable")
    ranks = np.empty(scores.size)
    ranks[order] = np.arange(1, scores.size + 1)
    weights = (1.0 / ranks) ** (1.0 / temperature)
    by_score = weights / weights.sum()
    staleness = clock - np.asarray(last_played, dtype=np.float64)
    if np.any(staleness < 0):
        raise ValueError("a level cannot be played after the clock")
    by_staleness = staleness / staleness.sum() if staleness.sum() > 0 else np.full(scores.size, 1.0 / scores.size)
    return (1.0 - staleness_coefficient) * by_score + staleness_coefficient * by_staleness


def admit(levels: list[Level], level: Level, capacity: int) -> tuple[bool, int | None]:
    """Put ``level`` in ``levels`` (in place) if there is room or it scores above the lowest, which it replaces.

    Returns (admitted, env id of the level it replaced or None).
    """
    if len(levels) < capacity:
        levels.append(level)
        return True, None
    lowest = min(range(len(levels)), key=lambda i: (levels[i].score, i))
    if level.score > levels[lowest].score:
        evicted = levels[lowest].env_id
        levels[lowest] = level
        return True, evicted
    return False, None


def draw_replay(levels: list[Level], count: int, clock: int, rng: np.random.Generator, *, temperature: float,
                staleness_coefficient: float) -> list[int]:
    """Indices of ``min(count, len(levels))`` distinct levels drawn by the replay distribution."""
    p = replay_distribution([lv.score for lv in levels], [lv.last_played for lv in levels], clock,
                            temperature=temperature, staleness_coefficient=staleness_coefficient)
    p = np.maximum(p, 1e-300)  # every level keeps a (tiny) chance, so a draw without replacement always fills
    return [int(i) for i in rng.choice(len(levels), size=min(count, len(levels)), replace=False, p=p / p.sum())]
