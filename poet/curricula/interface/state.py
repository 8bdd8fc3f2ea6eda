"""A teacher's typed state to and from a checkpoint: one JSON document plus the agents' arrays.

``encode(state)`` walks a dataclass instance; agents (``Agent``) become
``{"agent": k}`` in the JSON, with their parameters and observation
statistics in arrays ``params_k``, ``count_k``, ``mean_k``, ``m2_k``.
``decode(State, document, arrays)`` rebuilds the instance from the
dataclass's type hints (dataclasses, ``list``, ``tuple``, ``dict`` with
string keys, ``X | None``, ``int``, ``float``, ``str``, ``bool``), so what
comes back has the types the teacher declared, and floats survive exactly
(JSON keeps a float's shortest repr, which reads back to the same double).
"""

from __future__ import annotations

import dataclasses
import types
import typing

import numpy as np

from poet.curricula.parts.population import Agent
from policies.normalizer import RunningStats


class StateError(ValueError):
    """A checkpoint's state that does not fit the teacher's ``State``; the message is one line."""


def encode(state) -> tuple[dict, dict]:
    """(JSON-able document, arrays) of the dataclass instance ``state``."""
    arrays: dict[str, np.ndarray] = {}

    def walk(value):
        if isinstance(value, Agent):
            k = len(arrays) // 4
            arrays.update({f"params_{k}": np.asarray(value.params, dtype=np.float64),
                           f"count_{k}": np.float64(value.stats.count), f"mean_{k}": np.asarray(value.stats.mean),
                           f"m2_{k}": np.asarray(value.stats.m2)})
            return {"agent": k, "name": value.name, "origin": value.origin}
        if dataclasses.is_dataclass(value):
            return {f.name: walk(getattr(value, f.name)) for f in dataclasses.fields(value)}
        if isinstance(value, (list, tuple)):
            return [walk(v) for v in value]
        if isinstance(value, dict):
            if not all(isinstance(k, str) for k in value):
                raise StateError(f"state dict keys must be strings, got {list(value)[:3]}")
            return {k: walk(v) for k, v in value.items()}
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        if isinstance(value, (int, np.integer)):
            return int(value)
        if isinstance(value, (float, np.floating)):
            return float(value)
        if value is None or isinstance(value, str):
            return value
        raise StateError(f"cannot save a {type(value).__name__} in a teacher's state")

    return walk(state), arrays


def check_state_type(kind, where: str = "State") -> None:
    """StateError (one line, naming the field) if a ``State`` dataclass declares a type ``decode`` cannot rebuild:
    a bare ``list``, ``tuple`` or ``dict`` (what would its items be?), a dict without string keys, a union of two
    types, or anything not listed in this module's docstring."""
    origin, args = typing.get_origin(kind), typing.get_args(kind)
    if kind is Agent or kind in (float, int, bool, str, typing.Any):
        return
    if dataclasses.is_dataclass(kind):
        try:
            hints = typing.get_type_hints(kind)
        except Exception as error:  # a forward reference that does not resolve
            raise StateError(f"{where}: its field types cannot be read ({error})") from None
        for field in dataclasses.fields(kind):
            check_state_type(hints[field.name], f"{where}.{field.name}")
        return
    if origin in (typing.Union, types.UnionType):
        others = [o for o in args if o is not type(None)]
        if len(others) == 1 and len(args) == 2:
            return check_state_type(others[0], where)
    elif origin is list and len(args) == 1:
        return check_state_type(args[0], f"{where}[]")
    elif origin is tuple and args:
        for arg in (args[:1] if len(args) == 2 and args[1] is Ellipsis else args):
            check_state_type(arg, f"{where}[]")
        return
    elif origin is dict and len(args) == 2 and args[0] is str:
        return check_state_type(args[1], f"{where}[]")
    name = getattr(kind, "__name__", None) if origin is None else None
    shown = name or str(kind).replace("typing.", "")
    raise StateError(f"{where} is a {shown}, which a checkpoint cannot save and restore; use list[X], "
                     "tuple[X, ...], dict[str, X], X | None, a dataclass, Agent, float, int, bool or str")


def decode(cls, document, arrays: dict):
    """The ``cls`` instance that ``encode`` wrote as ``document`` and ``arrays``."""
    try:
        return _read(cls, document, arrays, "state")
    except (KeyError, TypeError, ValueError, IndexError) as error:
        if isinstance(error, StateError):
            raise
        raise StateError(f"the checkpoint's teacher state does not fit {cls.__name__} ({error})") from None


def _read(kind, value, arrays, where: str):
    origin = typing.get_origin(kind)
    if kind is Agent:
        k = value["agent"]
        stats = RunningStats(count=float(arrays[f"count_{k}"]), mean=np.array(arrays[f"mean_{k}"]),
                             m2=np.array(arrays[f"m2_{k}"]))
        return Agent(str(value["name"]), np.array(arrays[f"params_{k}"], dtype=np.float64), stats,
                     str(value["origin"]))
    if dataclasses.is_dataclass(kind):
        hints = typing.get_type_hints(kind)
        names = [f.name for f in dataclasses.fields(kind)]
        if set(value) != set(names):
            raise StateError(f"{where} has keys {sorted(value)}, {kind.__name__} has {sorted(names)}")
        return kind(**{name: _read(hints[name], value[name], arrays, f"{where}.{name}") for name in names})
    if origin in (typing.Union, types.UnionType):
        options = typing.get_args(kind)
        if value is None and type(None) in options:
            return None
        (inner,) = [o for o in options if o is not type(None)]
        return _read(inner, value, arrays, where)
    if origin is list:
        (inner,) = typing.get_args(kind) or (typing.Any,)
        return [_read(inner, v, arrays, f"{where}[{i}]") for i, v in enumerate(value)]
    if origin is tuple:
        args = typing.get_args(kind)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_read(args[0], v, arrays, where) for v in value)
        return tuple(_read(a, v, arrays, where) for a, v in zip(args, value))
    if origin is dict:
        _, inner = typing.get_args(kind)
        return {str(k): _read(inner, v, arrays, f"{where}.{k}") for k, v in value.items()}
    if kind is float:
        return float(value)
    if kind is int:
        return int(value)
    if kind is bool:
        return bool(value)
    if kind is str:
        return str(value)
    if kind is typing.Any:
        return value
    raise StateError(f"{where}: a teacher's state cannot hold a {kind!r}")
