"""Policy files: one ``.npz`` (loaded with ``allow_pickle=False``) plus a JSON metadata entry.

Arrays: ``params`` (as many as the GRU's hidden size and the observation's size give: 9272 for the shipped
8 units on 43 values), ``obs_count`` (), ``obs_mean`` (O,), ``obs_m2`` (O,) for an observation of O values
(43, or 47 with foot contacts: the metadata's ``observation_version`` says which), and ``metadata``: a JSON string with the parameter layout,
the observation layout version, the training config and seed, and the
project version; and ``stance_widening`` (m) for a policy trained with its feet further out than under the
hips (``envs.pmtg.nominal_feet``), which every evaluation of it must use (``env_settings_of``).
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from importlib import metadata
from pathlib import Path

import numpy as np

from envs.observation import (
    CURRENT_LAYOUTS,
    OBSERVATION_SIZE,
    PREVIOUS_OBSERVATION_VERSIONS,
    observation_size_of,
    observation_version_of,
)
from envs.pmtg import MAX_STANCE_WIDENING, nominal_feet
from policies.network import hidden_size_of, layout_as_json
from policies.normalizer import RunningStats

FILE_FORMAT = "poet-policy-v1"


class PolicyFileError(ValueError):
    """A policy file that is missing, corrupt or does not fit this code; the message is one line."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_save_npz(path, **arrays) -> None:
    """Write ``arrays`` to ``path``, compressed, via a temporary file and ``os.replace``: never a half-written
    file. Compressed because numpy stores a JSON string as UTF-32 (4 bytes a character): a checkpoint's
    archive document would take four times its length."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            np.savez_compressed(stream, **arrays)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes it owner-only; give it a normal file's mode
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def project_version() -> str:
    """The installed toolkit's version (its package metadata: ``policies`` sits below ``poet`` and does not
    import it), or ``"unknown"`` when the code runs uninstalled."""
    try:
        return metadata.version("poet-locomotion")
    except metadata.PackageNotFoundError:
        return "unknown"


def save_policy(path, params: np.ndarray, stats: RunningStats, metadata: dict) -> None:
    params = np.asarray(params, dtype=np.float64)
    if params.ndim != 1:
        raise ValueError(f"policy parameters must be a flat vector, got shape {params.shape}")
    full = {
        "format": FILE_FORMAT,
        "layout": layout_as_json(hidden_size_of(params.size, stats.size), stats.size),
        "observation_version": observation_version_of(stats.size),
        "project_version": project_version(),
        **metadata,
    }
    atomic_save_npz(
        path,
        params=params,
        obs_count=np.float64(stats.count),
        obs_mean=stats.mean,
        obs_m2=stats.m2,
        metadata=np.array(json.dumps(full)),
    )


def controller_metadata(stance_widening: float) -> dict:
    """The controller's settings as a policy file's metadata records them: nothing for the default stance."""
    return {"stance_widening": float(stance_widening)} if stance_widening else {}


def env_settings_of(metadata: dict) -> dict:
    """The env settings a policy (its ``load_policy`` metadata) was trained with, to evaluate it with: a
    ``GRUPolicy``'s ``env_settings``."""
    return {"stance_widening": float(metadata.get("stance_widening", 0.0))}


def load_policy(path, *, observation_version: str | None = None) -> tuple[np.ndarray, RunningStats, dict]:
    """Read a policy file: (params, observation statistics, metadata); PolicyFileError if it is not usable.

    Any of today's observation layouts (``envs.observation.CURRENT_LAYOUTS``: with or without foot contacts)
    by default; an older ``observation_version`` is for ``policies.migrate`` only.
    """
    path = Path(path)
    if not path.is_file():
        raise PolicyFileError(f"policy file {path} does not exist")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as error:
        raise PolicyFileError(f"policy file {path} is not a readable .npz file ({error})") from None
    missing = {"params", "obs_count", "obs_mean", "obs_m2", "metadata"} - set(arrays)
    if missing:
        raise PolicyFileError(f"policy file {path} lacks {sorted(missing)}")
    try:
        metadata = json.loads(str(arrays["metadata"]))
    except json.JSONDecodeError as error:
        raise PolicyFileError(f"policy file {path} has unreadable metadata ({error})") from None
    if metadata.get("format") != FILE_FORMAT:
        raise PolicyFileError(f"policy file {path} has format {metadata.get('format')!r}, expected {FILE_FORMAT!r}")
    found = metadata.get("observation_version")
    wanted = tuple(CURRENT_LAYOUTS.values()) if observation_version is None else (observation_version,)
    if found not in wanted:
        if observation_version is None and found in PREVIOUS_OBSERVATION_VERSIONS:
            raise PolicyFileError(
                f"policy file {path} has the old observation layout {found!r} (it has no yaw-rate command input); "
                f"migrate it with 'poet policy migrate {path} --out NEW.npz' or retrain it"
            )
        raise PolicyFileError(
            f"policy file {path} was trained on observation layout {found!r}, this code has {' or '.join(map(repr, wanted))}"
        )
    size = observation_size_of(found) if found in CURRENT_LAYOUTS.values() else OBSERVATION_SIZE  # older ones had 43
    params = arrays["params"]
    try:
        layout = layout_as_json(hidden_size_of(params.size, size), size) if params.ndim == 1 else None
    except ValueError:
        layout = None
    if layout is None or metadata.get("layout") != layout:
        raise PolicyFileError(f"policy file {path} has parameter layout {metadata.get('layout')} and "
                              f"{params.size} parameters: this code has no such layout")
    if arrays["obs_mean"].shape != (size,) or arrays["obs_m2"].shape != (size,):
        raise PolicyFileError(f"policy file {path} has arrays of the wrong shape")
    if not (np.all(np.isfinite(params)) and np.all(np.isfinite(arrays["obs_mean"])) and np.all(np.isfinite(arrays["obs_m2"]))):
        raise PolicyFileError(f"policy file {path} holds non-finite numbers")
    widening = metadata.get("stance_widening", 0.0)
    try:
        if isinstance(widening, bool) or not isinstance(widening, (int, float)):  # JSON: a number, not "0.01"
            raise ValueError
        nominal_feet(widening)  # the controller's own range check
    except ValueError:
        raise PolicyFileError(f"policy file {path} has stance_widening {widening!r}: not a number in "
                              f"[-{MAX_STANCE_WIDENING}, {MAX_STANCE_WIDENING}] m") from None
    stats = RunningStats(size, float(arrays["obs_count"]), arrays["obs_mean"], arrays["obs_m2"])
    return params.astype(np.float64), stats, metadata


def training_chain(metadata: dict) -> list[dict]:
    """The phases behind a policy, itself first, each with its ``path`` (None for the file itself), ``kind``,
    ``trained_by``, ``seed``, ``iteration`` and ``env_steps`` where recorded: its ``init_policy`` records followed
    back to the phase that started from zero (a migrated file keeps its source's phase, so it is one link)."""
    chain, path, record = [], None, metadata
    while isinstance(record, dict):
        chain.append({"path": path, **{key: record.get(key) for key in
                                      ("kind", "trained_by", "seed", "iteration", "env_steps",
                                       "observation_version")}})
        init = record.get("init_policy")
        path, record = (init.get("path"), init.get("metadata")) if isinstance(init, dict) else (None, None)
    return chain
