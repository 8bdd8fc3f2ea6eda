"""The GRU + MLP policy as one flat parameter vector with a named layout.

Shapes (no biases, as in the thesis), 9272 parameters in all:

* ``gru_input``  (24, 29): update, reset and candidate weights on the
  normalised proprioceptive observation (its first 29 values);
* ``gru_hidden`` (24, 8): the same three gates on the hidden state;
* ``mlp_0`` (64, 51): hidden state (8) + whole normalised observation (43);
* ``mlp_1`` (64, 64);
* ``mlp_2`` (16, 64): tanh outputs, the action.

With all parameters zero the GRU state stays zero and the action is zero.
"""

from __future__ import annotations

import numpy as np

from envs import portable_math
from envs.observation import (
    ACTION_SIZE,
    FORWARD_SPEED_INDEX,
    OBSERVATION_SIZE,
    PROPRIOCEPTIVE_SIZE,
    YAW_RATE_COMMAND_INDEX,
)

HIDDEN_SIZE = 8
MLP_SIZES = (64, 64)
POLICY_LAYOUT = (
    ("gru_input", (3 * HIDDEN_SIZE, PROPRIOCEPTIVE_SIZE)),
    ("gru_hidden", (3 * HIDDEN_SIZE, HIDDEN_SIZE)),
    ("mlp_0", (MLP_SIZES[0], HIDDEN_SIZE + OBSERVATION_SIZE)),
    ("mlp_1", (MLP_SIZES[1], MLP_SIZES[0])),
    ("mlp_2", (ACTION_SIZE, MLP_SIZES[1])),
)
NUM_PARAMETERS = sum(int(np.prod(shape)) for _, shape in POLICY_LAYOUT)


TRAINABLE_CHOICES = ("all", "yaw_rate_command", "command_bias", *[name for name, _ in POLICY_LAYOUT])


def input_column(index: int) -> np.ndarray:
    """Indices into the flat vector (64,) of the first MLP layer's weights on observation value ``index``."""
    views = unflatten(np.arange(NUM_PARAMETERS, dtype=np.float64))
    return views["mlp_0"][:, HIDDEN_SIZE + index].astype(int)


def parameter_mask(trainable: str = "all") -> np.ndarray:
    """Which parameters (bool, (NUM_PARAMETERS,)) ARS may change.

    ``"all"``; ``"yaw_rate_command"``: only the first MLP layer's 64 weights
    on the yaw-rate command input, so that at a zero command the policy acts
    exactly as before (teaching a policy to turn on command while its gait
    stays as it was); ``"command_bias"``: the 64 on the forward command,
    which is always 1 and so acts as the first layer's bias; or
    comma-separated layer names of ``POLICY_LAYOUT`` and these.
    """
    mask = np.zeros(NUM_PARAMETERS, dtype=bool)
    views = unflatten(np.arange(NUM_PARAMETERS, dtype=np.float64))
    for part in (p.strip() for p in trainable.split(",")):
        if part == "all":
            mask[:] = True
        elif part == "yaw_rate_command":
            mask[input_column(YAW_RATE_COMMAND_INDEX)] = True
        elif part == "command_bias":
            mask[input_column(FORWARD_SPEED_INDEX)] = True
        elif part in views:
            mask[views[part].astype(int).ravel()] = True
        else:
            raise ValueError(f"unknown trainable part {part!r}; choose from {', '.join(TRAINABLE_CHOICES)}")
    return mask


def layout_as_json() -> list:
    return [[name, list(shape)] for name, shape in POLICY_LAYOUT]


def unflatten(params: np.ndarray) -> dict[str, np.ndarray]:
    """Views of the flat vector (NUM_PARAMETERS,) as the named weight matrices."""
    params = np.asarray(params, dtype=np.float64)
    if params.shape != (NUM_PARAMETERS,):
        raise ValueError(f"policy parameters must have shape ({NUM_PARAMETERS},), got {params.shape}")
    weights, start = {}, 0
    for name, shape in POLICY_LAYOUT:
        size = int(np.prod(shape))
        weights[name] = params[start : start + size].reshape(shape)
        start += size
    return weights


try:  # the compiled step (setup.py); the NumPy one below gives the same bits, slower
    from policies import _forward
except ImportError:  # a source tree that was not built
    _forward = None


class GRUPolicy:
    """Acts from raw observations: normalise, GRU over the proprioceptive part, MLP.

    ``params`` (NUM_PARAMETERS,) and a normaliser with ``normalize(obs)``.
    Call ``reset()`` at every episode start (zeroes the GRU state).  Every
    dot product adds its terms first to last, with no fused multiply-add, and
    tanh and exp are the C library's: an action has the same bits on every
    CPU (``policies/_forward.c``, or ``envs.portable_math`` without it).
    """

    def __init__(self, params: np.ndarray, normalizer, *, compiled: bool = True):
        weights = unflatten(params)
        self.normalizer = normalizer
        self.params = np.ascontiguousarray(params, dtype=np.float64)
        self.compiled = compiled and _forward is not None
        self.hidden = np.zeros(HIDDEN_SIZE)
        if self.compiled:  # the C step reads the flat vector; the transposes below are the NumPy step's
            return
        # Transposed weights for portable_math.matvec, which sums along the slow axis.
        self.gru_input_t = np.ascontiguousarray(weights["gru_input"].T)
        self.gru_hidden_gates_t = np.ascontiguousarray(weights["gru_hidden"][: 2 * HIDDEN_SIZE].T)
        self.gru_hidden_candidate_t = np.ascontiguousarray(weights["gru_hidden"][2 * HIDDEN_SIZE :].T)
        self.mlp_t = tuple(np.ascontiguousarray(weights[name].T) for name in ("mlp_0", "mlp_1", "mlp_2"))

    def reset(self) -> None:
        self.hidden = np.zeros(HIDDEN_SIZE)

    def act(self, observation: np.ndarray) -> np.ndarray:
        x = np.ascontiguousarray(self.normalizer.normalize(observation), dtype=np.float64)
        if self.compiled:
            action = np.empty(ACTION_SIZE)
            _forward.step(self.params, x, self.hidden, action)
            return action
        matvec, tanh = portable_math.matvec, portable_math.tanh
        h = self.hidden
        from_input = matvec(self.gru_input_t, x[:PROPRIOCEPTIVE_SIZE])
        gates = portable_math.sigmoid(from_input[: 2 * HIDDEN_SIZE] + matvec(self.gru_hidden_gates_t, h))
        update, reset = gates[:HIDDEN_SIZE], gates[HIDDEN_SIZE:]
        candidate = tanh(from_input[2 * HIDDEN_SIZE :] + matvec(self.gru_hidden_candidate_t, reset * h))
        h = (1.0 - update) * h + update * candidate
        self.hidden = h
        layer_0, layer_1, layer_2 = self.mlp_t
        y = tanh(matvec(layer_0, np.concatenate([h, x])))
        y = tanh(matvec(layer_1, y))
        return tanh(matvec(layer_2, y))
