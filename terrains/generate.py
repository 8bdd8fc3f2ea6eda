"""Procedural terrains from an 8-parameter encoding, as pure functions.

An encoding is 8 floats in [0, 1], in this order (see ``ENCODING_NAMES``)::

    0 mountains amplitude   1 mountains persistence
    2 steps height          3 steps side
    4 hills amplitude       5 hills feature size
    6 stairs height         7 stairs width

All zeros is flat ground.  A heightfield is a float32 array of shape
(ROWS, COLS) = (256, 256) in metres; rows run along y, columns along x; a cell
is ``CELL_SIZE`` = 0.025 m, so the field is a 6.4 m square centred on the
world origin, where the robot spawns.  It is the sum of four layers:

* mountains: fractal Perlin noise (``noise.pnoise2``), 6 octaves, 2 base
  periods across the field, amplitude ``0.1*e0`` m, persistence ``0.8*e1``;
* steps: square blocks of height uniform in ``[0, 0.1*e2]`` m and side
  ``ceil(30*e3) + 1`` cells;
* hills: OpenSimplex noise of amplitude ``0.1*e4`` m and feature size
  ``10 + 10*e5`` cells;
* stairs: steps rising along +x by ``0.05*e6`` m, tread ``ceil(8 + 30*e7) + 1``
  cells, with the tread under the spawn point (centred on it) at height 0.

Every layer draws its randomness from its own stream of ``seed``, so the same
(encoding, seed) gives the same array, bit for bit, in any process.
"""

from __future__ import annotations

import math

import noise
import numpy as np

from terrains.opensimplex_grid import noise2, permutation

ENCODING_NAMES = (
    "mountains_amplitude",
    "mountains_persistence",
    "steps_height",
    "steps_side",
    "hills_amplitude",
    "hills_feature_size",
    "stairs_height",
    "stairs_width",
)
ENCODING_SIZE = len(ENCODING_NAMES)
TERRAIN_TYPES = ("mountains", "steps", "hills", "stairs")  # encoding pairs (0, 1), (2, 3), (4, 5), (6, 7)
# Each type's pair: its height (amplitude, step or stair height; 0 = absent) and its shape (persistence, side,
# feature size, width).
HEIGHT_INDEX = {kind: 2 * k for k, kind in enumerate(TERRAIN_TYPES)}
SHAPE_INDEX = {kind: 2 * k + 1 for k, kind in enumerate(TERRAIN_TYPES)}
ROWS = COLS = 256
CELL_SIZE = 0.025  # metres
MOUNTAIN_OCTAVES = 6
MOUNTAIN_PERIODS = 2  # base-octave periods across the field

# Where layer parameters map to physical sizes.
MOUNTAIN_MAX_AMPLITUDE = 0.1
STEP_MAX_HEIGHT = 0.1
HILL_MAX_AMPLITUDE = 0.1
STAIR_MAX_RISE = 0.05


class EncodingError(ValueError):
    """A terrain encoding that is not 8 finite numbers in [0, 1]; the message is one line naming the entry."""


def validate_encoding(encoding) -> np.ndarray:
    """Return ``encoding`` as a float64 array of shape (8,), or raise EncodingError naming the bad entry."""
    try:
        values = np.asarray(encoding, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise EncodingError(f"terrain encoding must be {ENCODING_SIZE} numbers: {error}") from None
    if values.ndim != 1 or values.size != ENCODING_SIZE:
        raise EncodingError(
            f"terrain encoding must have {ENCODING_SIZE} values ({', '.join(ENCODING_NAMES)}), got shape {values.shape}"
        )
    for index, value in enumerate(values):
        if not math.isfinite(value):
            raise EncodingError(f"terrain encoding entry {index} ({ENCODING_NAMES[index]}) is {value}, not a finite number")
        if not 0.0 <= value <= 1.0:
            raise EncodingError(f"terrain encoding entry {index} ({ENCODING_NAMES[index]}) is {value}, outside [0, 1]")
    return values


def _layer_seeds(seed: int) -> list[int]:
    # One independent integer stream per layer, so changing one layer's
    # parameters never changes another layer's randomness.
    children = np.random.SeedSequence(int(seed)).spawn(4)
    return [int(child.generate_state(1)[0]) for child in children]


def mountains_layer(amplitude: float, persistence: float, seed: int) -> np.ndarray:
    """Fractal Perlin noise, float64 (ROWS, COLS), in [-amplitude, amplitude] metres."""
    if amplitude == 0.0:
        return np.zeros((ROWS, COLS))
    rng = np.random.default_rng(seed)
    offset_x, offset_y = rng.uniform(0, 1024, size=2)
    base = int(rng.integers(0, 256))
    scale = MOUNTAIN_PERIODS / COLS
    xs = offset_x + np.arange(COLS) * scale
    ys = offset_y + np.arange(ROWS) * scale
    pnoise = np.frompyfunc(
        lambda x, y: noise.pnoise2(x, y, octaves=MOUNTAIN_OCTAVES, persistence=persistence, base=base), 2, 1
    )
    # pnoise2 divides the octave sum by the sum of octave weights: values stay in [-1, 1].
    values = pnoise(xs[None, :], ys[:, None]).astype(np.float64)
    return amplitude * values


def steps_layer(max_height: float, side: int, seed: int) -> np.ndarray:
    """Square blocks of side ``side`` cells with heights uniform in [0, max_height]; (ROWS, COLS)."""
    if max_height == 0.0:
        return np.zeros((ROWS, COLS))
    rng = np.random.default_rng(seed)
    blocks = math.ceil(ROWS / side)
    heights = rng.uniform(0.0, max_height, size=(blocks, blocks))
    return np.kron(heights, np.ones((side, side)))[:ROWS, :COLS]


def hills_layer(amplitude: float, feature_size: float, seed: int) -> np.ndarray:
    """OpenSimplex noise with features of ``feature_size`` cells, in [-amplitude, amplitude]; (ROWS, COLS)."""
    if amplitude == 0.0:
        return np.zeros((ROWS, COLS))
    rng = np.random.default_rng(seed)
    offset_x, offset_y = rng.uniform(0, 1024, size=2)
    perm = permutation(int(rng.integers(0, 2**31)))
    xs = offset_x + np.arange(COLS) / feature_size
    ys = offset_y + np.arange(ROWS) / feature_size
    grid_x, grid_y = np.meshgrid(xs, ys)
    return amplitude * noise2(grid_x, grid_y, perm)


def stairs_layer(rise: float, tread: int) -> np.ndarray:
    """Stairs rising by ``rise`` m every ``tread`` cells along +x (columns), 0 at the centre; (ROWS, COLS)."""
    if rise == 0.0:
        return np.zeros((ROWS, COLS))
    # The tread at height 0 is centred on the field's centre (between columns
    # 127 and 128), so the robot spawns on a flat tread.
    step_index = np.floor((np.arange(COLS) - COLS // 2 + tread // 2) / tread)
    return np.broadcast_to(rise * step_index, (ROWS, COLS)).astype(np.float64)


def layer_parameters(encoding) -> dict:
    """The physical parameters an encoding stands for (amplitudes in metres, sizes in cells)."""
    e = validate_encoding(encoding)
    return {
        "mountains_amplitude_m": MOUNTAIN_MAX_AMPLITUDE * e[0],
        "mountains_persistence": 0.8 * e[1],
        "steps_max_height_m": STEP_MAX_HEIGHT * e[2],
        "steps_side_cells": math.ceil(30 * e[3]) + 1,
        "hills_amplitude_m": HILL_MAX_AMPLITUDE * e[4],
        "hills_feature_size_cells": 10 + 10 * e[5],
        "stairs_rise_m": STAIR_MAX_RISE * e[6],
        "stairs_tread_cells": math.ceil(8 + 30 * e[7]) + 1,
    }


def type_encoding(kind: str, height: float, shape: float = 0.5) -> tuple:
    """The encoding of one terrain type alone (the others absent): ``height`` and ``shape`` at the type's
    ``HEIGHT_INDEX`` and ``SHAPE_INDEX``; EncodingError for an unknown type or a value outside [0, 1]."""
    if kind not in HEIGHT_INDEX:
        raise EncodingError(f"unknown terrain type {kind!r}; choose from {', '.join(TERRAIN_TYPES)}")
    values = [0.0] * ENCODING_SIZE
    values[HEIGHT_INDEX[kind]], values[SHAPE_INDEX[kind]] = float(height), float(shape)
    return tuple(float(v) for v in validate_encoding(values))


def present_types(encoding) -> tuple[str, ...]:
    """The terrain types an encoding has (``TERRAIN_TYPES`` order): those whose height parameter is above 0."""
    e = validate_encoding(encoding)
    return tuple(kind for kind in TERRAIN_TYPES if e[HEIGHT_INDEX[kind]] > 0.0)


def heightfield(encoding, seed: int = 0) -> np.ndarray:
    """The terrain for ``encoding`` and ``seed``: float32 array of shape (256, 256), metres.

    Pure: the same arguments give the same array, bit for bit.  Raises
    EncodingError for an encoding of the wrong length or with a NaN, inf or
    out-of-range entry.
    """
    params = layer_parameters(encoding)
    mountain_seed, step_seed, hill_seed, _ = _layer_seeds(seed)
    height = mountains_layer(params["mountains_amplitude_m"], params["mountains_persistence"], mountain_seed)
    height = height + steps_layer(params["steps_max_height_m"], params["steps_side_cells"], step_seed)
    height = height + hills_layer(params["hills_amplitude_m"], params["hills_feature_size_cells"], hill_seed)
    height = height + stairs_layer(params["stairs_rise_m"], params["stairs_tread_cells"])
    return height.astype(np.float32)
