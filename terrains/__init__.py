"""Terrain generation: the 8-parameter encoding, heightfields, caching and pictures."""

from terrains.generate import (
    CELL_SIZE,
    COLS,
    ENCODING_NAMES,
    ENCODING_SIZE,
    ROWS,
    heightfield,
    layer_parameters,
    validate_encoding,
)
from terrains.cache import TerrainCache
from terrains.test_set import load_encodings, default_test_set

FLAT = (0.0,) * ENCODING_SIZE

__all__ = [
    "CELL_SIZE",
    "COLS",
    "ENCODING_NAMES",
    "ENCODING_SIZE",
    "FLAT",
    "ROWS",
    "TerrainCache",
    "default_test_set",
    "heightfield",
    "layer_parameters",
    "load_encodings",
    "validate_encoding",
]
