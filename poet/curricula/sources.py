"""Where envs come from: the hand-made grid (a file in ``runs/``) and mutation of eligible parents."""

from __future__ import annotations

import dataclasses

import numpy as np

from terrains import ENCODING_SIZE, TERRAIN_TYPES
from terrains.test_set import RUNS_DIR, read_encoded_items

DEFAULT_GRID = RUNS_DIR / "grid.json"


def load_grid(path=DEFAULT_GRID) -> list[dict]:
    """The grid's cells: dicts with ``name``, ``type``, ``level`` and ``encoding`` (8,); ValueError (one line) if bad."""
    return [{"name": str(cell.get("name", f"cell_{index}")), "type": str(cell.get("type", "")),
             "level": int(cell.get("level", 0)), "encoding": tuple(encoding)}
            for index, (cell, encoding) in enumerate(read_encoded_items(path, "grid file", "cells",
                                                                        {"name", "type", "level"}, "cell"))]


def dominant_type(encoding) -> str:
    """The terrain type whose first (height or amplitude) parameter is largest; "flat" if all are zero."""
    encoding = np.asarray(encoding, dtype=np.float64)
    heights = encoding[0::2]
    if not np.any(heights > 0):
        return "flat"
    return TERRAIN_TYPES[int(np.argmax(heights))]


@dataclasses.dataclass(frozen=True)
class Mutation:
    """Each entry moves with ``probability`` by U(-``scale``, ``scale``), then is clipped to [0, 1].

    A child equal to its parent (no entry moved, or every move clipped away)
    is drawn again, up to ``max_tries`` times.
    """

    probability: float = 0.5
    scale: float = 0.15
    max_tries: int = 20

    def __post_init__(self):
        if not 0.0 < self.probability <= 1.0 or not 0.0 < self.scale <= 1.0:
            raise ValueError("mutation probability and scale must be in (0, 1]")

    def mutate(self, encoding, rng: np.random.Generator) -> tuple:
        parent = np.asarray(encoding, dtype=np.float64)
        child = parent
        for _ in range(self.max_tries):
            moved = rng.random(ENCODING_SIZE) < self.probability
            child = np.clip(parent + moved * rng.uniform(-self.scale, self.scale, ENCODING_SIZE), 0.0, 1.0)
            if np.any(child != parent):
                break
        return tuple(float(v) for v in child)

    def children(self, parents: list, count: int, rng: np.random.Generator) -> list[tuple[int, tuple]]:
        """``count`` (parent index, child encoding) pairs, parents drawn uniformly from ``parents`` (encodings)."""
        if not parents:
            return []
        chosen = rng.integers(0, len(parents), size=count)
        return [(int(i), self.mutate(parents[int(i)], rng)) for i in chosen]


@dataclasses.dataclass
class MutationSettings:
    """A teacher's mutation keys (open-ended POET and generalist, ACCEL): ``mutation()`` is their ``Mutation``."""

    mutation_probability: float = 0.5
    mutation_scale: float = 0.15

    def __post_init__(self):
        self.mutation()

    def mutation(self) -> Mutation:
        return Mutation(self.mutation_probability, self.mutation_scale)


@dataclasses.dataclass(frozen=True)
class RandomBox:
    """Domain randomisation's terrain source: each terrain type present with ``type_probability``, its two
    parameters then uniform in [0, 1] (absent types are 0); the all-absent draw is flat ground.

    ``height_scale`` < 1 draws easy terrains: each type's first parameter (its height or amplitude) uniform in
    [0, ``height_scale``] instead (ACCEL's "easy" base levels).
    """

    type_probability: float = 0.5
    height_scale: float = 1.0

    def __post_init__(self):
        if not 0.0 <= self.type_probability <= 1.0:
            raise ValueError("random_type_probability must be in [0, 1]")
        if not 0.0 < self.height_scale <= 1.0:
            raise ValueError("the height scale of new levels must be in (0, 1]")

    def draw(self, rng: np.random.Generator) -> tuple:
        present = np.repeat(rng.random(len(TERRAIN_TYPES)) < self.type_probability, 2)
        values = rng.random(ENCODING_SIZE)  # drawn for every entry, so one type's presence leaves the others' values
        values[0::2] *= self.height_scale
        return tuple(float(v) for v in np.where(present, values, 0.0))
