"""Running observation statistics, mergeable across workers (Chan et al.'s parallel formula)."""

from __future__ import annotations

import numpy as np

from envs.observation import OBSERVATION_SIZE, PASS_THROUGH

VARIANCE_FLOOR = 1e-4  # std at least 0.01: constant inputs (the command) normalise to 0, not inf


class RunningStats:
    """Count, mean and sum of squared deviations (M2) of vectors of one size."""

    def __init__(self, size: int | None = None, count: float = 0.0, mean=None, m2=None):
        # The size is the mean's when one is given, else ``size``, else the observation's without foot contacts.
        self.size = len(mean) if mean is not None else (OBSERVATION_SIZE if size is None else int(size))
        self.count = float(count)
        self.mean = np.zeros(self.size) if mean is None else np.array(mean, dtype=np.float64)
        self.m2 = np.zeros(self.size) if m2 is None else np.array(m2, dtype=np.float64)

    def push_batch(self, samples: np.ndarray) -> None:
        """Add samples of shape (n, size)."""
        samples = np.asarray(samples, dtype=np.float64).reshape(-1, self.size)
        if len(samples) == 0:
            return
        batch = RunningStats(self.size, len(samples), samples.mean(axis=0), ((samples - samples.mean(axis=0)) ** 2).sum(axis=0))
        self.merge(batch)

    def merge(self, other: "RunningStats") -> None:
        """Fold ``other`` into these statistics; equals the statistics of the pooled samples."""
        if other.count == 0:
            return
        if self.count == 0:
            self.count, self.mean, self.m2 = other.count, other.mean.copy(), other.m2.copy()
            return
        total = self.count + other.count
        delta = other.mean - self.mean
        self.mean = self.mean + delta * (other.count / total)
        self.m2 = self.m2 + other.m2 + delta * delta * (self.count * other.count / total)
        self.count = total

    @property
    def variance(self) -> np.ndarray:
        return self.m2 / self.count if self.count > 0 else np.ones(self.size)

    def copy(self) -> "RunningStats":
        return RunningStats(self.size, self.count, self.mean, self.m2)


class Normalizer:
    """A frozen snapshot of running statistics that maps observations to (obs - mean) / std.

    The command and the target direction (the last 3 values,
    ``envs.observation.PASS_THROUGH``) pass through unchanged: the command is
    constant (1) while walking forward, so normalising would turn it into a
    zero, and unnormalised it gives the bias-free network a constant input;
    the target direction is a unit vector already, and its statistics from a
    policy migrated from an older layout would be those of a constant.

    Workers use a frozen ``Normalizer`` for a whole iteration (so a +delta
    and a -delta rollout see the same one) and report the observations they
    saw as ``RunningStats``, which the learner merges after the iteration.
    """

    def __init__(self, stats: RunningStats | None = None):
        self.stats = (stats or RunningStats()).copy()
        self.mean = self.stats.mean.copy()
        self.std = np.sqrt(np.maximum(self.stats.variance, VARIANCE_FLOOR))
        self.mean[PASS_THROUGH] = 0.0
        self.std[PASS_THROUGH] = 1.0
        self.inverse_std = 1.0 / self.std

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        return (observation - self.mean) * self.inverse_std
