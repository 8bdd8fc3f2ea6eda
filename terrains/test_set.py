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


def load_encodings(path) -> list[dict]:
    """Read ``{"terrains": [{"name": str, "encoding": [8 floats], "seed": int}, ...]}``.

    Returns the list of terrain dicts, each encoding validated; raises
    ValueError with a one-line reason for a missing, malformed or invalid file.
    """
    path = Path(path)
    document = read_json(path, "encodings file")
    if not isinstance(document, dict) or not isinstance(document.get("terrains"), list):
        raise ValueError(f"encodings file {path} must hold an object with a 'terrains' list")
    terrains = []
    for index, item in enumerate(document["terrains"]):
        if not isinstance(item, dict) or "encoding" not in item:
            raise ValueError(f"encodings file {path}: terrain {index} has no 'encoding'")
        unknown = set(item) - {"name", "encoding", "seed", "kind"}
        if unknown:
            raise ValueError(f"encodings file {path}: terrain {index} has unknown keys {sorted(unknown)}")
        try:
            encoding = validate_encoding(item["encoding"])
        except ValueError as error:
            raise ValueError(f"encodings file {path}: terrain {index}: {error}") from None
        terrains.append(
            {
                "name": str(item.get("name", f"terrain_{index}")),
                "kind": str(item.get("kind", "")),
                "encoding": [float(v) for v in encoding],
                "seed": int(item.get("seed", 0)),
            }
        )
    return terrains


def default_test_set() -> list[dict]:
    """The 8 held-out test terrains shipped in ``runs/test_set.json``."""
    return load_encodings(DEFAULT_TEST_SET)
