"""Policy networks and policy files."""

from policies.files import PolicyFileError, atomic_save_npz, env_settings_of, load_policy, save_policy
from policies.network import (
    NUM_PARAMETERS,
    POLICY_LAYOUT,
    GRUPolicy,
    add_foot_contacts,
    grow_hidden,
    input_column,
    num_parameters,
    unflatten,
)
from policies.normalizer import Normalizer, RunningStats

PRETRAINED_DIR = __import__("pathlib").Path(__file__).resolve().parent / "pretrained"
PRETRAINED_FLAT = PRETRAINED_DIR / "a1_flat.npz"
# The pre-trained policy before it learned to turn on command, migrated to today's observation
# layout (it acts exactly as before and ignores the yaw-rate command): the init of every run reported before.
PRETRAINED_FLAT_NO_STEERING = PRETRAINED_DIR / "a1_flat_no_steering.npz"
# The flagship: ``poet run open-generalist --budget long --seed 0`` from PRETRAINED_FLAT_NO_STEERING (as it was
# then, layout v2), migrated to today's layout (docs/curricula.md).
PRETRAINED_OPEN_GENERALIST = PRETRAINED_DIR / "a1_open_generalist.npz"

__all__ = [
    "GRUPolicy",
    "NUM_PARAMETERS",
    "Normalizer",
    "POLICY_LAYOUT",
    "PRETRAINED_FLAT",
    "PRETRAINED_FLAT_NO_STEERING",
    "PRETRAINED_OPEN_GENERALIST",
    "PolicyFileError",
    "RunningStats",
    "add_foot_contacts",
    "atomic_save_npz",
    "env_settings_of",
    "grow_hidden",
    "input_column",
    "load_policy",
    "num_parameters",
    "save_policy",
    "unflatten",
]
