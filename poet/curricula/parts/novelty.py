"""Novelty of an encoding: its mean Euclidean distance to the k nearest encodings of the archive."""

from __future__ import annotations

import numpy as np

from envs import portable_math


def novelty(candidate, archive, *, k: int = 5) -> float:
    """``candidate`` (8,), ``archive`` (n, 8): mean distance to the min(k, n) nearest; inf if the archive is empty."""
    archive = np.asarray(archive, dtype=np.float64).reshape(-1, np.size(candidate))
    if len(archive) == 0:
        return float("inf")
    distances = np.sort(portable_math.row_norms(archive - np.asarray(candidate, dtype=np.float64)))
    return float(distances[: max(1, min(k, len(distances)))].mean())


def novelties(candidates, archive, *, k: int = 5) -> np.ndarray:
    """Novelty (m,) of each of ``candidates`` (m, 8) against the same archive (n, 8)."""
    return np.array([novelty(c, archive, k=k) for c in np.asarray(candidates, dtype=np.float64)])
