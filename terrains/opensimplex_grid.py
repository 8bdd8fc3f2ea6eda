"""OpenSimplex 2-D noise evaluated on a whole grid at once.

The ``opensimplex`` package evaluates its 2-D noise one point at a time in
Python unless numba is installed (about 13 us a point here, 0.9 s for a
256 x 256 field; with numba 0.1 s a call but ~7 s to import and
multi-threaded).  This module computes exactly the same function (the
package's ``noise2``, KdotJPG's original OpenSimplex) with NumPy arrays, using
the package's own seeded permutation table, so a terrain costs milliseconds.
``tests/test_terrains.py`` checks it against ``opensimplex.OpenSimplex.noise2``.
"""

from __future__ import annotations

import numpy as np
import opensimplex

_STRETCH = -0.211324865405187  # (1/sqrt(2+1)-1)/2
_SQUISH = 0.366025403784439  # (sqrt(2+1)-1)/2
_NORM = 47.0
_GRADIENTS = np.array([5, 2, 2, 5, -5, 2, -2, 5, 5, -2, 2, -5, -5, -2, -2, -5], dtype=np.float64)


def permutation(seed: int) -> np.ndarray:
    """The package's permutation table for ``seed``: int64 array of shape (256,)."""
    return np.asarray(opensimplex.OpenSimplex(seed=int(seed))._perm, dtype=np.int64)


def _contribution(perm, xsb, ysb, dx, dy):
    attn = 2.0 - dx * dx - dy * dy
    index = perm[(perm[xsb & 0xFF] + ysb) & 0xFF] & 0x0E
    value = _GRADIENTS[index] * dx + _GRADIENTS[index + 1] * dy
    attn = np.where(attn > 0, attn, 0.0)
    attn *= attn
    return attn * attn * value


def noise2(x: np.ndarray, y: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """OpenSimplex noise at points (x, y), arrays of one shape; returns that shape, in [-1, 1]."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    stretch = (x + y) * _STRETCH
    xs, ys = x + stretch, y + stretch
    xsb = np.floor(xs).astype(np.int64)
    ysb = np.floor(ys).astype(np.int64)
    squish = (xsb + ysb) * _SQUISH
    xins, yins = xs - xsb, ys - ysb
    in_sum = xins + yins
    dx0 = x - (xsb + squish)
    dy0 = y - (ysb + squish)

    value = _contribution(perm, xsb + 1, ysb, dx0 - 1 - _SQUISH, dy0 - _SQUISH)
    value += _contribution(perm, xsb, ysb + 1, dx0 - _SQUISH, dy0 - 1 - _SQUISH)

    lower = in_sum <= 1  # inside the triangle at (0,0); else the one at (1,1)
    xgty = xins > yins
    # Triangle (0,0): is (0,0) one of the two closest vertices?
    zins_lo = 1 - in_sum
    near0_lo = (zins_lo > xins) | (zins_lo > yins)
    # Triangle (1,1)
    zins_hi = 2 - in_sum
    near0_hi = (zins_hi < xins) | (zins_hi < yins)
    s2 = 2 * _SQUISH

    ext_xsb = np.where(
        lower,
        np.where(near0_lo, np.where(xgty, xsb + 1, xsb - 1), xsb + 1),
        np.where(near0_hi, np.where(xgty, xsb + 2, xsb), xsb),
    )
    ext_ysb = np.where(
        lower,
        np.where(near0_lo, np.where(xgty, ysb - 1, ysb + 1), ysb + 1),
        np.where(near0_hi, np.where(xgty, ysb, ysb + 2), ysb),
    )
    ext_dx = np.where(
        lower,
        np.where(near0_lo, np.where(xgty, dx0 - 1, dx0 + 1), dx0 - 1 - s2),
        np.where(near0_hi, np.where(xgty, dx0 - 2 - s2, dx0 - s2), dx0),
    )
    ext_dy = np.where(
        lower,
        np.where(near0_lo, np.where(xgty, dy0 + 1, dy0 - 1), dy0 - 1 - s2),
        np.where(near0_hi, np.where(xgty, dy0 - s2, dy0 - 2 - s2), dy0),
    )
    # The base vertex is (0,0) in the lower triangle and (1,1) in the upper one.
    base_xsb = np.where(lower, xsb, xsb + 1)
    base_ysb = np.where(lower, ysb, ysb + 1)
    base_dx = np.where(lower, dx0, dx0 - 1 - s2)
    base_dy = np.where(lower, dy0, dy0 - 1 - s2)

    value += _contribution(perm, base_xsb, base_ysb, base_dx, base_dy)
    value += _contribution(perm, ext_xsb, ext_ysb, ext_dx, ext_dy)
    return value / _NORM
