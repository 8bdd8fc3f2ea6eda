"""Reading JSON configs into dataclasses: unknown keys are errors, nested dataclasses by field type.

Configs come in layers (a dataclass's defaults, a budget's preset, a ``--config`` file, an algorithm's section
of it, a command's flags), and ``layered`` is the one rule that stacks them: a later layer wins key by key, and
an object (``"ars": {"directions": 8}``) is merged key by key into the one below, so it changes only the keys
it names.
"""

from __future__ import annotations

import dataclasses
import json
import typing
from pathlib import Path


class ConfigError(ValueError):
    """Settings that cannot be used, from a config file or a command's flags; the message is one line."""


def from_dict(cls, data: dict, where: str = "config"):
    """Build dataclass ``cls`` from ``data``; nested dataclass fields take nested dicts."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where} must be a JSON object")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(f"unknown {where} key(s) {unknown}; known: {sorted(fields)}")
    hints = typing.get_type_hints(cls)
    values = {}
    for name, value in data.items():
        kind = hints[name]
        if dataclasses.is_dataclass(kind):
            values[name] = from_dict(kind, value, f"{where}.{name}")
        else:
            values[name] = _checked(value, kind, f"{where} key {name!r}")
    try:
        return cls(**values)
    except (TypeError, ValueError) as error:
        raise ConfigError(f"bad {where}: {error}") from None


def _checked(value, kind, where: str):
    """``value`` if it is of the simple type ``kind`` (an int may stand for a float); ConfigError if not."""
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if kind in (int, float, str, bool) and (not isinstance(value, kind) or (kind is int and isinstance(value, bool))):
        raise ConfigError(f"{where} must be {kind.__name__}, got {json_type(value)} {value!r}")
    return value


def json_type(value) -> str:
    return {bool: "boolean", int: "integer", float: "number", str: "string", list: "array", dict: "object"}.get(
        type(value), type(value).__name__)


def to_dict(config) -> dict:
    return dataclasses.asdict(config)


def layered(*layers: dict) -> dict:
    """The layers stacked, later over earlier (see the module's docstring)."""
    out: dict = {}
    for layer in layers:
        for key, value in layer.items():
            out[key] = layered(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def load_config(cls, path) -> object:
    """Dataclass ``cls`` from the JSON file ``path`` layered over ``cls``'s defaults."""
    path = Path(path)
    data = _parse_json(path, "config file")
    if not isinstance(data, dict):
        raise ConfigError(f"config {path.name} must be a JSON object")
    return from_dict(cls, layered(to_dict(cls()), data), where=f"config {path.name}")


def read_config_file(path, what: str = "config file") -> dict:
    """The JSON object in the file ``path``; ConfigError (one line, naming it as ``what``) if it is missing, is
    not JSON or holds something else."""
    document = _parse_json(Path(path), what)
    if not isinstance(document, dict):
        raise ConfigError(f"{what} {path} must hold a JSON object")
    return document


def _parse_json(path: Path, what: str):
    """The JSON in the file ``path``; ConfigError (one line, naming it as ``what``) if it is missing or not JSON."""
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{what} {path} does not exist") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ConfigError(f"{what} {path} is not valid JSON: {error}".splitlines()[0]) from None
