"""Arithmetic whose result does not depend on the CPU: the same bits on every x86-64 machine.

Three things make NumPy code give other last bits on another CPU, and a
walking robot turns one bit into another episode:

* BLAS (``@``, ``np.dot``, ``np.linalg``): OpenBLAS picks a kernel for the
  CPU, and its kernels add in other orders and fuse multiply-adds;
* NumPy's vectorised transcendental functions (``np.tanh`` on AVX2,
  ``np.exp``, ``np.sin`` and more on AVX-512), which round differently
  from the C library and from each other;
* the C library's own variants (``envs.libm``).

What stays the same everywhere: IEEE-754 operations on single elements
(``+ - * /``, ``sqrt``, comparisons, ``floor``), which NumPy applies element
by element with or without vector instructions; NumPy's sums, whose order is
fixed by its source (row by row along a slow axis, a fixed pairwise tree
along the fast one); and the C library's functions called one value at a
time through ``math``, once ``envs.libm`` has pinned which variant runs.
This module builds what the data path needs from those alone.  The
functions here take float64 arrays and return float64 arrays.
"""

from __future__ import annotations

import math

import numpy as np

_tanh, _sin, _cos = math.tanh, math.sin, math.cos
_EXP_OVERFLOW = 709.782712893384  # above this exp(x) is no longer a finite double


def _exp(value: float) -> float:
    return math.exp(value) if not value > _EXP_OVERFLOW else math.inf  # NaN goes to math.exp and stays NaN


def _log(value: float) -> float:
    if value > 0 or value != value:
        return math.log(value)
    return -math.inf if value == 0 else math.nan


def matvec(weights_t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``weights_t.T @ x`` for ``weights_t`` (n, m) and ``x`` (n,): the rows scaled and added first to last.

    The weights are passed transposed so that the sum runs along the slow
    axis, which NumPy adds row after row, never as a tree or with FMA.
    """
    return np.add.reduce(weights_t * x[:, None], axis=0)


def combine(coefficients: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """``coefficients @ vectors`` for (k,) and (k, p): sum of ``coefficients[i] * vectors[i]``, i ascending."""
    coefficients = np.asarray(coefficients, dtype=np.float64)
    vectors = np.asarray(vectors, dtype=np.float64)
    if len(coefficients) == 0:
        return np.zeros(vectors.shape[1:])
    return matvec(vectors, coefficients)


def dot(a: np.ndarray, b: np.ndarray) -> float:
    """The inner product of two 1-D arrays, exactly rounded (``math.fsum`` of the products)."""
    return math.fsum((np.asarray(a, dtype=np.float64) * np.asarray(b, dtype=np.float64)).tolist())


def norm(x: np.ndarray) -> float:
    """The Euclidean norm of a 1-D array."""
    return math.sqrt(dot(x, x))


def row_norms(x: np.ndarray) -> np.ndarray:
    """The Euclidean norm of each row of ``x`` (n, d)."""
    x = np.asarray(x, dtype=np.float64)
    return np.sqrt(np.add.reduce(x * x, axis=1))


def rotate(matrix, vector) -> np.ndarray:
    """``matrix @ vector`` for a 3x3 matrix (nested or (3, 3)) and a 3-vector, term by term."""
    (a, b, c), (d, e, f), (g, h, i) = np.asarray(matrix, dtype=np.float64).tolist()
    x, y, z = (float(v) for v in vector)
    return np.array([a * x + b * y + c * z, d * x + e * y + f * z, g * x + h * y + i * z])


def rotate_transposed(matrix, vector) -> np.ndarray:
    """``matrix.T @ vector`` for a 3x3 matrix and a 3-vector, term by term."""
    (a, b, c), (d, e, f), (g, h, i) = np.asarray(matrix, dtype=np.float64).tolist()
    x, y, z = (float(v) for v in vector)
    return np.array([a * x + d * y + g * z, b * x + e * y + h * z, c * x + f * y + i * z])


def _elementwise(function, x) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    return np.fromiter(map(function, x.ravel().tolist()), dtype=np.float64, count=x.size).reshape(x.shape)


def tanh(x) -> np.ndarray:
    return _elementwise(_tanh, x)


def exp(x) -> np.ndarray:
    return _elementwise(_exp, x)


def sin(x) -> np.ndarray:
    return _elementwise(_sin, x)


def cos(x) -> np.ndarray:
    return _elementwise(_cos, x)


def log(x) -> np.ndarray:
    return _elementwise(_log, x)


def sigmoid(x) -> np.ndarray:
    """1 / (1 + exp(-x)), with exp from the C library."""
    return 1.0 / (1.0 + exp(-np.asarray(x, dtype=np.float64)))
