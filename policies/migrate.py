"""Turning a policy file of an older observation layout into one of today's (``a1-pmtg-obs-v3``).

Observation values 40-42 were, and are (``envs.observation``):

* v1: the command (1, 0, 0), always that value;
* v2: the forward command 1 and the target direction (cos e, -sin e) for a
  heading error e;
* v3: the command (1, 0, yaw rate), with the yaw rate set by the heading loop
  or a constant command.

From v1 the migration zeroes the first MLP layer's weights on 41-42 (their
inputs were always 0), so the policy acts exactly as before.  From v2 it adds
the weights on the cosine (which is 1 on course) to those on the forward
command (always 1) and zeroes 41-42: the policy acts exactly as the old one
did while on course, and exactly everywhere if the old weights on the sine
were zero (as in a policy migrated from v1 and never trained on its heading).
Every other parameter and the normaliser's statistics stay as they were; the
migrated policy ignores the yaw-rate command until it is trained on it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from envs.observation import FORWARD_SPEED_INDEX, PREVIOUS_OBSERVATION_VERSIONS
from policies.files import PolicyFileError, load_policy, save_policy
from policies.network import input_column

_V1, _V2 = PREVIOUS_OBSERVATION_VERSIONS


def migrate_params(params: np.ndarray, version: str) -> tuple[np.ndarray, bool]:
    """(v3 parameters (NUM_PARAMETERS,), whether they act exactly as before everywhere) of ``version`` ones."""
    migrated = np.array(params, dtype=np.float64)
    lateral, yaw_rate = input_column(FORWARD_SPEED_INDEX + 1), input_column(FORWARD_SPEED_INDEX + 2)
    exact = True
    if version == _V2:
        migrated[input_column(FORWARD_SPEED_INDEX)] += migrated[lateral]  # cos e = 1 on course
        exact = bool(np.all(migrated[yaw_rate] == 0.0)) and bool(np.all(params[lateral] == 0.0))
    elif version != _V1:
        raise PolicyFileError(f"no migration from observation layout {version!r}")
    migrated[lateral] = 0.0
    migrated[yaw_rate] = 0.0
    return migrated, exact


def migrate_policy_file(source, destination, *, overwrite: bool = False) -> dict:
    """Write ``destination``: the v1 or v2 policy ``source`` in today's layout.  Returns the new metadata.

    The old metadata is kept whole under ``migrated_from``, so the training
    chain stays readable; ``migrated_from["exact"]`` says whether the new file
    acts exactly as the old one in every state.  PolicyFileError if
    ``source`` is not a v1 or v2 policy or ``destination`` exists (unless
    ``overwrite``).
    """
    source, destination = Path(source), Path(destination)
    if destination.exists() and not overwrite:
        raise PolicyFileError(f"{destination} exists; choose another --out")
    for version in PREVIOUS_OBSERVATION_VERSIONS:
        try:
            params, stats, metadata = load_policy(source, observation_version=version)
            break
        except PolicyFileError:
            continue
    else:
        current = load_policy(source)[2]["observation_version"]  # raises what is wrong with the file, if anything ...
        raise PolicyFileError(f"policy file {source} already has observation layout {current!r}")  # ... or this
    new_params, exact = migrate_params(params, version)
    kept = {key: value for key, value in metadata.items() if key not in ("format", "layout", "observation_version", "project_version")}
    new_metadata = {**kept, "kind": "migrated",
                    "migrated_from": {"path": str(source), "observation_version": version, "exact": exact,
                                      "metadata": metadata}}
    save_policy(destination, new_params, stats, new_metadata)
    return load_policy(destination)[2]
