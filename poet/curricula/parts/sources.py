"""Where envs come from: the hand-made grid (a file in ``runs/``) and mutation of eligible parents."""

from __future__ import annotations

import dataclasses

import numpy as np

from terrains import ENCODING_SIZE, HEIGHT_INDEX, TERRAIN_TYPES
from terrains.test_set import RUNS_DIR, TerrainFileError, read_encoded_items, read_json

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
    heights = encoding[[HEIGHT_INDEX[kind] for kind in TERRAIN_TYPES]]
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
        values[[HEIGHT_INDEX[kind] for kind in TERRAIN_TYPES]] *= self.height_scale
        return tuple(float(v) for v in np.where(present, values, 0.0))


REGIONS = {"hard": RUNS_DIR / "region_hard.json"}  # shipped target regions by name


@dataclasses.dataclass(frozen=True)
class Region:
    """A box of the encoding space, ``low`` <= e <= ``high`` entry by entry; draws are uniform in it.

    Domain randomisation on a target region (``random``'s ``region``) is the
    plain baseline that trains where it is tested.
    """

    low: tuple
    high: tuple
    name: str = ""

    def __post_init__(self):
        low, high = np.asarray(self.low, dtype=np.float64), np.asarray(self.high, dtype=np.float64)
        label = f"region {self.name}" if self.name else "a region"
        if low.size == 0 or high.size == 0:
            raise ValueError(f"{label} is empty: it needs 'low' and 'high', {ENCODING_SIZE} numbers each")
        if low.shape != (ENCODING_SIZE,) or high.shape != (ENCODING_SIZE,):
            raise ValueError(f"{label} needs 'low' and 'high' of {ENCODING_SIZE} numbers each, got {low.size} and "
                             f"{high.size}")
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise ValueError(f"{label}'s bounds must be finite numbers")
        if np.any(low < 0.0) or np.any(high > 1.0):
            raise ValueError(f"{label} lies outside [0, 1]^{ENCODING_SIZE}")
        if np.any(low > high):
            bad = int(np.flatnonzero(low > high)[0])
            raise ValueError(f"{label}'s lower bound is above its upper one at entry {bad} ({low[bad]} > {high[bad]})")

    def draw(self, rng: np.random.Generator) -> tuple:
        low, high = np.asarray(self.low), np.asarray(self.high)
        return tuple(float(v) for v in low + (high - low) * rng.random(ENCODING_SIZE))

    def contains(self, encoding) -> bool:
        encoding = np.asarray(encoding, dtype=np.float64)
        return bool(np.all(encoding >= np.asarray(self.low)) and np.all(encoding <= np.asarray(self.high)))

    def to_json(self) -> dict:
        return {"name": self.name, "low": list(self.low), "high": list(self.high)}


@dataclasses.dataclass
class BoxSettings:
    """Where a teacher's fresh levels come from: the random box, or a ``region`` (a shipped region's name or a
    region file) when one is given.  Mixed into a teacher's ``Settings``."""

    random_type_probability: float = 0.5  # the box: domain randomisation's
    region: str = ""  # "" the whole box; else a region's name (runs/region_*.json) or file

    def __post_init__(self):
        self.box()

    def box(self):
        return load_region(self.region) if self.region else RandomBox(self.random_type_probability)


def load_region(spec: str) -> Region:
    """A region by shipped name (``REGIONS``) or from a JSON file ``{"low": [...], "high": [...]}``."""
    path = REGIONS.get(spec, spec)
    document = read_json(path, "region file")
    if not isinstance(document, dict):
        raise TerrainFileError(f"region file {path} must hold a JSON object")
    unknown = set(document) - {"name", "low", "high", "description", "how"}
    if unknown:
        raise TerrainFileError(f"region file {path} has unknown key(s) {sorted(unknown)}")
    try:
        return Region(tuple(float(v) for v in document.get("low", [])), tuple(float(v) for v in document.get("high", [])),
                      str(document.get("name", spec)))
    except (TypeError, ValueError) as error:
        raise TerrainFileError(f"region file {path}: {error}") from None
