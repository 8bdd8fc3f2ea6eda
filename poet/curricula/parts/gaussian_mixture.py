"""A Gaussian mixture (full covariance) fitted by EM, in arithmetic that no CPU changes (``envs.portable_math``).

ALP-GMM fits one on every window of (task, ALP) points and draws tasks from
it, so the fit feeds the run: scikit-learn's, through BLAS and LAPACK, gives
other last bits, then other components, on another CPU.  This one follows
scikit-learn's ``GaussianMixture`` (k-means start, ``reg_covar`` 1e-6 on the
diagonal, stop when the mean log-likelihood gains less than ``tol`` 1e-3,
at most 100 EM steps, AIC), with every sum in a fixed order and every
logarithm and exponential from the C library one value at a time.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from envs import portable_math

REG_COVAR = 1e-6
TOL = 1e-3
MAX_ITER = 100
KMEANS_ITER = 10
_LOG_2PI = math.log(2.0 * math.pi)


@dataclasses.dataclass
class Fit:
    weights: np.ndarray  # (k,)
    means: np.ndarray  # (k, d)
    covariances: np.ndarray  # (k, d, d)
    log_likelihood: float  # summed over the points

    def aic(self) -> float:
        k, d = self.means.shape
        parameters = k * d + k * d * (d + 1) // 2 + k - 1
        return -2.0 * self.log_likelihood + 2.0 * parameters


def cholesky(matrix) -> np.ndarray:
    """The lower factor L (d, d) with L L^T = ``matrix``; pivots below ``REG_COVAR`` are raised to it."""
    a = np.asarray(matrix, dtype=np.float64).tolist()
    d = len(a)
    low = [[0.0] * d for _ in range(d)]
    for i in range(d):
        for j in range(i + 1):
            total = a[i][j]
            for c in range(j):
                total -= low[i][c] * low[j][c]
            if i == j:
                low[i][i] = math.sqrt(max(total, REG_COVAR))
            else:
                low[i][j] = total / low[j][j]
    return np.array(low)


def transform(low: np.ndarray, z) -> np.ndarray:
    """L z for a lower-triangular L (d, d) and z (d,), each row summed first to last."""
    rows, z = low.tolist(), [float(v) for v in z]
    out = []
    for i, row in enumerate(rows):
        total = row[0] * z[0]
        for c in range(1, i + 1):
            total += row[c] * z[c]
        out.append(total)
    return np.array(out)


def _log_gaussian(points: np.ndarray, mean: np.ndarray, covariance: np.ndarray) -> np.ndarray:
    """log N(x | mean, covariance) for each row of ``points`` (n, d)."""
    low = cholesky(covariance)
    d = len(mean)
    diff = points - mean
    solved = np.empty_like(diff)
    for r in range(d):  # forward substitution L z = diff, one column at a time over all points
        column = diff[:, r].copy()
        for c in range(r):
            column -= low[r, c] * solved[:, c]
        solved[:, r] = column / low[r, r]
    log_det = 2.0 * math.fsum(math.log(low[r, r]) for r in range(d))
    return -0.5 * (d * _LOG_2PI + log_det + np.add.reduce(solved * solved, axis=1))


def _log_sum_exp(values: np.ndarray) -> np.ndarray:
    """log sum_k exp(values[:, k]) for each row, components added first to last."""
    top = values.max(axis=1)
    total = np.zeros(len(values))
    for k in range(values.shape[1]):
        total += portable_math.exp(values[:, k] - top)
    return top + portable_math.log(total)


def _kmeans_responsibilities(points: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    """One-hot (n, k) labels of Lloyd's k-means from a k-means++ start."""
    n = len(points)
    centres = [points[int(rng.integers(n))]]
    for _ in range(1, k):
        nearest = np.min([np.add.reduce((points - c) ** 2, axis=1) for c in centres], axis=0)
        total = math.fsum(nearest.tolist())
        if total <= 0:
            centres.append(points[int(rng.integers(n))])
            continue
        cumulative = np.cumsum(nearest)
        centres.append(points[min(int(np.searchsorted(cumulative, rng.random() * cumulative[-1], side="right")), n - 1)])
    centres = np.array(centres)
    labels = None
    for _ in range(KMEANS_ITER):
        distances = np.stack([np.add.reduce((points - c) ** 2, axis=1) for c in centres], axis=1)
        new_labels = np.argmin(distances, axis=1)  # first on ties
        if labels is not None and np.array_equal(new_labels, labels):
            break
        labels = new_labels
        for j in range(k):
            if np.any(labels == j):
                centres[j] = np.add.reduce(points[labels == j], axis=0) / np.count_nonzero(labels == j)
    responsibilities = np.zeros((n, k))
    responsibilities[np.arange(n), labels] = 1.0
    return responsibilities


def _m_step(points: np.ndarray, responsibilities: np.ndarray):
    n, d = points.shape
    counts = np.add.reduce(responsibilities, axis=0) + 10 * np.finfo(np.float64).eps
    means, covariances = [], []
    for j in range(responsibilities.shape[1]):
        weight = responsibilities[:, j]
        mean = np.add.reduce(weight[:, None] * points, axis=0) / counts[j]
        diff = points - mean
        covariance = np.add.reduce(weight[:, None, None] * diff[:, :, None] * diff[:, None, :], axis=0) / counts[j]
        covariances.append(covariance + REG_COVAR * np.eye(d))
        means.append(mean)
    return counts / n, np.array(means), np.array(covariances)


def fit(points, k: int, *, seed: int) -> Fit:
    """EM from a seeded k-means start; the fit with its summed log-likelihood."""
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or len(points) < k:
        raise ValueError(f"a mixture of {k} components needs at least {k} points of one dimension")
    responsibilities = _kmeans_responsibilities(points, k, np.random.default_rng(seed))
    weights, means, covariances = _m_step(points, responsibilities)
    previous = -math.inf
    for _ in range(MAX_ITER):
        weighted = np.stack([_log_gaussian(points, means[j], covariances[j]) + math.log(weights[j])
                             for j in range(k)], axis=1)
        per_point = _log_sum_exp(weighted)
        mean_log_likelihood = math.fsum(per_point.tolist()) / len(points)
        weights, means, covariances = _m_step(points, portable_math.exp(weighted - per_point[:, None]))
        if abs(mean_log_likelihood - previous) < TOL:
            break
        previous = mean_log_likelihood
    weighted = np.stack([_log_gaussian(points, means[j], covariances[j]) + math.log(weights[j]) for j in range(k)],
                        axis=1)
    return Fit(weights, means, covariances, math.fsum(_log_sum_exp(weighted).tolist()))
