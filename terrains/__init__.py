"""Terrain generation: the 8-parameter encoding, heightfields, caching and pictures."""

from terrains.cache import TerrainCache
from terrains.generate import (
    CELL_SIZE,
    COLS,
    ENCODING_NAMES,
    ENCODING_SIZE,
    HEIGHT_INDEX,
    ROWS,
    SHAPE_INDEX,
    TERRAIN_TYPES,
    EncodingError,
    heightfield,
    layer_parameters,
    present_types,
    type_encoding,
    validate_encoding,
)
from terrains.test_set import (
    RUN_TEST_SETS,
    TEST_SETS,
    TerrainFileError,
    broad_test_set,
    default_test_set,
    draw_broad_test_set,
    load_encodings,
    named_test_set,
)

FLAT = (0.0,) * ENCODING_SIZE

__all__ = [
    "CELL_SIZE",
    "COLS",
    "ENCODING_NAMES",
    "ENCODING_SIZE",
    "FLAT",
    "HEIGHT_INDEX",
    "ROWS",
    "SHAPE_INDEX",
    "TERRAIN_TYPES",
    "EncodingError",
    "TerrainFileError",
    "TerrainCache",
    "RUN_TEST_SETS",
    "TEST_SETS",
    "broad_test_set",
    "default_test_set",
    "draw_broad_test_set",
    "heightfield",
    "layer_parameters",
    "load_encodings",
    "named_test_set",
    "present_types",
    "type_encoding",
    "validate_encoding",
]
