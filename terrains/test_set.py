"""Reading lists of encodings from JSON files, and the shipped held-out test set."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from terrains.generate import TERRAIN_TYPES, EncodingError, validate_encoding

try:  # installed: runs/ is the package poet_runs (setup.cfg)
    import poet_runs

    RUNS_DIR = Path(poet_runs.__file__).resolve().parent
except ImportError:  # a source tree that was never installed
    RUNS_DIR = Path(__file__).resolve().parent.parent / "runs"
DEFAULT_TEST_SET = RUNS_DIR / "test_set.json"
BROAD_TEST_SET = RUNS_DIR / "test_set_broad.json"
HARD_TEST_SET = RUNS_DIR / "test_set_hard.json"
# The shipped test sets by the name comparisons use: the hand-made hard frontier and the broad draw, which
# every run is tested on, and the hard set (results/hard_target: the hardest of many levels drawn from
# runs/region_hard.json), which `poet evaluate` and `poet terrain render` take so far.
RUN_TEST_SETS = {"handmade": DEFAULT_TEST_SET, "broad": BROAD_TEST_SET}
TEST_SETS = {**RUN_TEST_SETS, "hard": HARD_TEST_SET}
# What `poet tune` scores trials on: levels from the hard region and the broad distribution, disjoint from every
# test set in levels and terrain seeds (experiments/tuning/make_validation_sets.py), so tuning flatters no test.
VALIDATION_SETS = {"hard": RUNS_DIR / "validation_set_hard.json", "broad": RUNS_DIR / "validation_set_broad.json"}


class TerrainFileError(ValueError):
    """A terrain, test-set or grid file that is missing, is not JSON or holds a bad item; one line naming it."""


def read_json(path, what: str):
    """Parse the JSON file at ``path``; TerrainFileError with a one-line reason naming it as ``what``."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise TerrainFileError(f"{what} {path} does not exist") from None
    except (OSError, json.JSONDecodeError) as error:
        raise TerrainFileError(f"{what} {path} is not valid JSON: {error}") from None


def read_encoded_items(path, what: str, list_key: str, allowed: set, item_word: str) -> list[tuple[dict, list[float]]]:
    """The items of ``{list_key: [{..., "encoding": [8 floats]}, ...]}`` in the JSON file ``path``.

    Returns (item, validated encoding) pairs; TerrainFileError with a one-line
    reason naming the file (as ``what``) for a missing, malformed or invalid
    file, an item without an encoding or with keys outside ``allowed``.
    """
    path = Path(path)
    document = read_json(path, what)
    items = document.get(list_key) if isinstance(document, dict) else None
    if not isinstance(items, list) or not items:
        raise TerrainFileError(f"{what} {path} must hold an object with a non-empty '{list_key}' list")
    out = []
    for index, item in enumerate(items):
        if not isinstance(item, dict) or "encoding" not in item:
            raise TerrainFileError(f"{what} {path}: {item_word} {index} has no 'encoding'")
        unknown = set(item) - allowed - {"encoding"}
        if unknown:
            raise TerrainFileError(f"{what} {path}: {item_word} {index} has unknown keys {sorted(unknown)}")
        try:
            encoding = validate_encoding(item["encoding"])
        except EncodingError as error:
            raise TerrainFileError(f"{what} {path}: {item_word} {index}: {error}") from None
        out.append((item, [float(v) for v in encoding]))
    return out


def load_encodings(path) -> list[dict]:
    """Read ``{"terrains": [{"name": str, "encoding": [8 floats], "seed": int}, ...]}``.

    Returns the list of terrain dicts, each encoding validated; raises
    TerrainFileError with a one-line reason for a missing, malformed or invalid file.
    """
    return [{"name": str(item.get("name", f"terrain_{index}")), "kind": str(item.get("kind", "")),
             "encoding": encoding, "seed": int(item.get("seed", 0))}
            for index, (item, encoding) in enumerate(read_encoded_items(path, "encodings file", "terrains",
                                                                        {"name", "seed", "kind"}, "terrain"))]


# Shipped sets a config may name instead of giving a file (``test_set_file``, ``broad_test_set_file``).
SHIPPED_SETS = {**TEST_SETS, **{f"validation_{name}": path for name, path in VALIDATION_SETS.items()}}


def set_file(value: str, default: Path) -> Path:
    """The file a config's test-set setting names: ``default`` for "", a shipped set by its name
    (``SHIPPED_SETS``: handmade, broad, hard, validation_hard, validation_broad), else the path given."""
    if not value:
        return Path(default)
    return Path(SHIPPED_SETS.get(value, value))


def default_test_set() -> list[dict]:
    """The held-out test terrains shipped in ``runs/test_set.json`` (12 since version 2; version 1 is ``runs/test_set_v1.json``)."""
    return load_encodings(DEFAULT_TEST_SET)


def named_test_set(name: str) -> list[dict]:
    """A shipped test set by its name in ``TEST_SETS``; TerrainFileError naming the choices for another name."""
    if name not in TEST_SETS:
        raise TerrainFileError(f"unknown test set {name!r}; choose from {', '.join(TEST_SETS)}")
    return load_encodings(TEST_SETS[name])


def broad_test_set() -> list[dict]:
    """The broad held-out test set shipped in ``runs/test_set_broad.json`` (``draw_broad_test_set``)."""
    return load_encodings(BROAD_TEST_SET)


def draw_broad_test_set(count: int, *, seed: int, first_terrain_seed: int = 200) -> list[dict]:
    """``count`` terrains drawn from the broad test distribution, as ``load_encodings`` returns them.

    Each terrain: the number of terrain types present, k, uniform in 1..4;
    which k of the four types, uniform among the subsets of that size; each
    present type's two parameters uniform in [0, 1], the absent types' 0.
    So a quarter are single-type terrains and a quarter mix all four, unlike
    domain randomisation's box (each type present with probability 0.5, so
    flat ground 1/16 of the time and all four types also 1/16).  Terrain i
    has the terrain seed ``first_terrain_seed + i``.  Deterministic in
    ``seed``.
    """
    if count < 1:
        raise ValueError("count must be at least 1")
    rng = np.random.default_rng(seed)
    terrains = []
    for index in range(count):
        present = rng.choice(len(TERRAIN_TYPES), size=int(rng.integers(1, len(TERRAIN_TYPES) + 1)), replace=False)
        values = rng.random(2 * len(TERRAIN_TYPES))
        encoding = [round(float(values[i]), 3) if i // 2 in present else 0.0 for i in range(2 * len(TERRAIN_TYPES))]
        kinds = sorted(TERRAIN_TYPES[t] for t in present)
        terrains.append({"name": f"broad_{index:02d}_{'+'.join(kinds)}", "kind": "single" if len(kinds) == 1 else "mixed",
                         "encoding": encoding, "seed": first_terrain_seed + index})
    return terrains
