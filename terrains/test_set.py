"""Reading lists of encodings from JSON files, and the shipped held-out test set."""

from __future__ import annotations

import json
from pathlib import Path

from terrains.generate import validate_encoding

RUNS_DIR = Path(__file__).resolve().parent.parent / "runs"
DEFAULT_TEST_SET = RUNS_DIR / "test_set.json"


def read_json(path, what: str):
    """Parse the JSON file at ``path``; ValueError with a one-line reason naming it as ``what``."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"{what} {path} does not exist") from None
    except (OSError, json.JSONDecodeError) as error:
        raise ValueError(f"{what} {path} is not valid JSON: {error}") from None


def read_encoded_items(path, what: str, list_key: str, allowed: set, item_word: str) -> list[tuple[dict, list[float]]]:
    """The items of ``{list_key: [{..., "encoding": [8 floats]}, ...]}`` in the JSON file ``path``.

    Returns (item, validated encoding) pairs; ValueError with a one-line
    reason naming the file (as ``what``) for a missing, malformed or invalid
    file, an item without an encoding or with keys outside ``allowed``.
    """
    path = Path(path)
    document = read_json(path, what)
    items = document.get(list_key) if isinstance(document, dict) else None
    if not isinstance(items, list) or not items:
        raise ValueError(f"{what} {path} must hold an object with a non-empty '{list_key}' list")
    out = []
    for index, item in enumerate(items):
        if not isinstance(item, dict) or "encoding" not in item:
            raise ValueError(f"{what} {path}: {item_word} {index} has no 'encoding'")
        unknown = set(item) - allowed - {"encoding"}
        if unknown:
            raise ValueError(f"{what} {path}: {item_word} {index} has unknown keys {sorted(unknown)}")
        try:
            encoding = validate_encoding(item["encoding"])
        except ValueError as error:
            raise ValueError(f"{what} {path}: {item_word} {index}: {error}") from None
        out.append((item, [float(v) for v in encoding]))
    return out


def load_encodings(path) -> list[dict]:
    """Read ``{"terrains": [{"name": str, "encoding": [8 floats], "seed": int}, ...]}``.

    Returns the list of terrain dicts, each encoding validated; raises
    ValueError with a one-line reason for a missing, malformed or invalid file.
    """
    return [{"name": str(item.get("name", f"terrain_{index}")), "kind": str(item.get("kind", "")),
             "encoding": encoding, "seed": int(item.get("seed", 0))}
            for index, (item, encoding) in enumerate(read_encoded_items(path, "encodings file", "terrains",
                                                                        {"name", "seed", "kind"}, "terrain"))]


def default_test_set() -> list[dict]:
    """The held-out test terrains shipped in ``runs/test_set.json`` (12 since version 2; version 1 is ``runs/test_set_v1.json``)."""
    return load_encodings(DEFAULT_TEST_SET)
