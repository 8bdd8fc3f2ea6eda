"""Hand-made progressions: terrain levels with promotion and demotion, and a ramp towards a target terrain.

Both judge the agent by the mean distance it walks in a few fixed
evaluation episodes at its current point (the env's 7-s episodes; what the
pre-trained policy walks on flat ground is in docs/benchmarks.md).
"""

from __future__ import annotations

import numpy as np


def next_level(level: int, *, distance: float, fell: float, top: int, promote_m: float, demote_m: float) -> int:
    """The level after an evaluation at ``level`` (1 .. ``top``).

    Promoted (one up, at most ``top``) when the mean distance is at least
    ``promote_m`` with no fall; demoted (one down, at least 1) when it is
    below ``demote_m`` or more than half the episodes fell (``fell`` is the
    share that did); otherwise it stays.  As legged_gym's terrain levels and
    the agile-quadruped report's curriculum: walk far enough to go up, fall
    or walk too little to go down.
    """
    if not 1 <= level <= top:
        raise ValueError(f"level {level} outside 1..{top}")
    if distance < demote_m or fell > 0.5:
        return max(1, level - 1)
    if distance >= promote_m and fell == 0:
        return min(top, level + 1)
    return level


def ramp_encoding(target, position: float) -> tuple:
    """The point ``position`` (0 = flat ground, 1 = ``target``) on the line from flat ground to ``target``."""
    position = float(np.clip(position, 0.0, 1.0))
    return tuple(float(position * v) for v in target)


def ramp_advance(position: float, *, distance: float, fell: float, step: float, success_m: float) -> float:
    """The ramp's next position: ``step`` further (at most 1) after a success (mean distance at least
    ``success_m``, no fall), else where it was (the biped report's curriculum never goes back)."""
    if distance >= success_m and fell == 0:
        return min(1.0, position + step)
    return position
