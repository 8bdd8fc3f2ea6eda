"""Turning a policy file of an older observation layout into one of today's.

``a1-pmtg-obs-v1`` -> ``a1-pmtg-obs-v2``: inputs 41 and 42 were the lateral
speed and yaw-rate commands, always 0, and are now the target direction in
the base's heading frame.  The migration zeroes the weights the first MLP
layer gives them (and leaves every other parameter and the normaliser's
statistics as they were), so the migrated policy acts exactly as the old one
did; it only starts to use its heading once it is trained further.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from envs.observation import OBSERVATION_VERSION
from policies.files import PolicyFileError, load_policy, save_policy
from policies.network import parameter_mask

_V1 = "a1-pmtg-obs-v1"


def migrate_v1_params(params: np.ndarray) -> np.ndarray:
    """The v2 parameters (NUM_PARAMETERS,) of v1 parameters: zero weights on the target-direction inputs."""
    migrated = np.array(params, dtype=np.float64)
    migrated[parameter_mask("target_direction")] = 0.0
    return migrated


def migrate_policy_file(source, destination, *, overwrite: bool = False) -> dict:
    """Write ``destination``: the v1 policy ``source`` in today's layout.  Returns the new metadata.

    The old metadata is kept whole under ``migrated_from``, so the training
    chain stays readable.  PolicyFileError if ``source`` is not a v1 policy
    or ``destination`` exists (unless ``overwrite``).
    """
    source, destination = Path(source), Path(destination)
    if destination.exists() and not overwrite:
        raise PolicyFileError(f"{destination} exists; choose another --out")
    try:
        params, stats, metadata = load_policy(source, observation_version=_V1)
    except PolicyFileError as error:
        try:
            load_policy(source)
        except PolicyFileError:
            raise error from None
        raise PolicyFileError(f"policy file {source} already has observation layout {OBSERVATION_VERSION!r}") from None
    kept = {key: value for key, value in metadata.items() if key not in ("format", "layout", "observation_version", "project_version")}
    new_metadata = {**kept, "kind": "migrated",
                    "migrated_from": {"path": str(source), "observation_version": _V1, "metadata": metadata}}
    save_policy(destination, migrate_v1_params(params), stats, new_metadata)
    return load_policy(destination)[2]
