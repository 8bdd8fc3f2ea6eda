"""A bounded least-recently-used cache of heightfields keyed by (encoding, seed)."""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from terrains.generate import heightfield, validate_encoding


class TerrainCache:
    """Generates each (encoding, seed) terrain once and keeps the ``capacity`` most recent.

    Keys round the encoding to 12 decimals so that an encoding read back from
    JSON finds the terrain generated from the original floats.
    """

    def __init__(self, *, capacity: int = 64):
        if capacity < 1:
            raise ValueError("terrain cache capacity must be at least 1")
        self.capacity = capacity
        self._items: OrderedDict[tuple, np.ndarray] = OrderedDict()
        self.hits = 0
        self.misses = 0

    @staticmethod
    def key(encoding, seed: int) -> tuple:
        values = validate_encoding(encoding)
        return (tuple(round(float(v), 12) for v in values), int(seed))

    def get(self, encoding, seed: int) -> np.ndarray:
        """The heightfield, float32 (256, 256), read-only."""
        key = self.key(encoding, seed)
        if key in self._items:
            self.hits += 1
            self._items.move_to_end(key)
            return self._items[key]
        self.misses += 1
        field = heightfield(key[0], key[1])
        field.setflags(write=False)
        self._items[key] = field
        if len(self._items) > self.capacity:
            self._items.popitem(last=False)
        return field

    def __contains__(self, item) -> bool:
        encoding, seed = item
        return self.key(encoding, seed) in self._items

    def __len__(self) -> int:
        return len(self._items)
