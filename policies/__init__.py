"""Policy networks and policy files."""

from policies.files import PolicyFileError, load_policy, save_policy
from policies.network import NUM_PARAMETERS, POLICY_LAYOUT, GRUPolicy
from policies.normalizer import Normalizer, RunningStats

PRETRAINED_DIR = __import__("pathlib").Path(__file__).resolve().parent / "pretrained"
PRETRAINED_FLAT = PRETRAINED_DIR / "a1_flat.npz"

__all__ = [
    "GRUPolicy",
    "NUM_PARAMETERS",
    "Normalizer",
    "POLICY_LAYOUT",
    "PRETRAINED_FLAT",
    "PolicyFileError",
    "RunningStats",
    "load_policy",
    "save_policy",
]
