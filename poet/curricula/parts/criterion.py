"""The minimal criterion: a child env is admitted only if its score lies between two bounds.

The score is the best agent's mean score over a few evaluation episodes.
Below ``lower`` the env is too hard to teach anything; above ``upper`` it is
already solved.  ``docs/curricula.md`` says how the defaults were measured.
"""

from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass(frozen=True)
class MinimalCriterion:
    lower: float
    upper: float

    def __post_init__(self):
        if not (np.isfinite(self.lower) and np.isfinite(self.upper)) or self.lower >= self.upper:
            raise ValueError(f"minimal criterion bounds must be finite with lower < upper, got {self.lower}, {self.upper}")

    def admits(self, score: float) -> bool:
        return bool(self.lower <= score <= self.upper)

    def filter(self, scores) -> np.ndarray:
        """Boolean mask (n,) of the scores (n,) that pass."""
        scores = np.asarray(scores, dtype=np.float64)
        return (scores >= self.lower) & (scores <= self.upper)
