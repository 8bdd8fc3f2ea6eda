"""The GRU + MLP policy as one flat parameter vector with a named layout.

Shapes (no biases, as in the thesis) for the GRU's hidden size H (8 in the thesis and the shipped
policies: 9272 parameters in all):

* ``gru_input``  (3H, 29): update, reset and candidate weights on the
  normalised proprioceptive observation (its first 29 values);
* ``gru_hidden`` (3H, H): the same three gates on the hidden state;
* ``mlp_0`` (64, H + O): hidden state + whole normalised observation (O values: 43, or 47 with foot
  contacts, ``envs.observation``);
* ``mlp_1`` (64, 64);
* ``mlp_2`` (16, 64): tanh outputs, the action.

For one observation size the parameter count fixes H (it grows with H); the observation size is the
policy's normaliser's (two (H, O) pairs can share a count: 18 units on 43 values and 17 on 47).  With all
parameters zero the GRU state stays zero and the action is zero; ``grow_hidden`` gives a policy more hidden
units, and ``add_foot_contacts`` the foot-contact inputs, that act exactly as it did until training moves
their zero weights.
"""

from __future__ import annotations

import warnings

import numpy as np

from envs import portable_math
from envs.observation import (
    ACTION_SIZE,
    CURRENT_LAYOUTS,
    FOOT_CONTACT_SLICE,
    FORWARD_SPEED_INDEX,
    OBSERVATION_SIZE,
    PROPRIOCEPTIVE_SIZE,
    YAW_RATE_COMMAND_INDEX,
)

HIDDEN_SIZE = 8  # the thesis's, and every shipped policy's
MAX_HIDDEN_SIZE = 64  # the compiled step's buffers
MLP_SIZES = (64, 64)


def policy_layout(hidden_size: int = HIDDEN_SIZE, observation_size: int = OBSERVATION_SIZE) -> tuple:
    """The named shapes of the flat vector for a GRU of ``hidden_size`` units reading ``observation_size``
    values (43, or 47 with foot contacts)."""
    if observation_size not in CURRENT_LAYOUTS:
        raise ValueError(f"observations have {' or '.join(map(str, CURRENT_LAYOUTS))} values, not {observation_size}")
    return (
        ("gru_input", (3 * hidden_size, PROPRIOCEPTIVE_SIZE)),
        ("gru_hidden", (3 * hidden_size, hidden_size)),
        ("mlp_0", (MLP_SIZES[0], hidden_size + observation_size)),
        ("mlp_1", (MLP_SIZES[1], MLP_SIZES[0])),
        ("mlp_2", (ACTION_SIZE, MLP_SIZES[1])),
    )


def num_parameters(hidden_size: int = HIDDEN_SIZE, observation_size: int = OBSERVATION_SIZE) -> int:
    return sum(int(np.prod(shape)) for _, shape in policy_layout(hidden_size, observation_size))


POLICY_LAYOUT = policy_layout(HIDDEN_SIZE)
NUM_PARAMETERS = num_parameters(HIDDEN_SIZE)
_HIDDEN_SIZE_OF = {(num_parameters(h, o), o): h for o in CURRENT_LAYOUTS for h in range(1, MAX_HIDDEN_SIZE + 1)}


def hidden_size_of(count: int, observation_size: int = OBSERVATION_SIZE) -> int:
    """The GRU's hidden size of a flat vector of ``count`` parameters reading ``observation_size`` values;
    ValueError if no layout has that many."""
    if (count, observation_size) not in _HIDDEN_SIZE_OF:
        raise ValueError(f"policy parameters on {observation_size} observation values must number "
                         f"{num_parameters(HIDDEN_SIZE, observation_size)} (a GRU of {HIDDEN_SIZE} units) or as "
                         f"many as another hidden size from 1 to {MAX_HIDDEN_SIZE} gives, got {count}")
    return _HIDDEN_SIZE_OF[count, observation_size]


TRAINABLE_CHOICES = ("all", "yaw_rate_command", "command_bias", *[name for name, _ in POLICY_LAYOUT])


def input_column(index: int, hidden_size: int = HIDDEN_SIZE, observation_size: int = OBSERVATION_SIZE) -> np.ndarray:
    """Indices into the flat vector (64,) of the first MLP layer's weights on observation value ``index``."""
    views = unflatten(np.arange(num_parameters(hidden_size, observation_size), dtype=np.float64), observation_size)
    return views["mlp_0"][:, hidden_size + index].astype(int)


def parameter_mask(trainable: str = "all", hidden_size: int = HIDDEN_SIZE,
                   observation_size: int = OBSERVATION_SIZE) -> np.ndarray:
    """Which parameters (bool, (num_parameters(hidden_size),)) ARS may change.

    ``"all"``; ``"yaw_rate_command"``: only the first MLP layer's 64 weights
    on the yaw-rate command input, so that at a zero command the policy acts
    exactly as before (teaching a policy to turn on command while its gait
    stays as it was); ``"command_bias"``: the 64 on the forward command,
    which is always 1 and so acts as the first layer's bias; or
    comma-separated layer names of ``POLICY_LAYOUT`` and these.
    """
    count = num_parameters(hidden_size, observation_size)
    mask = np.zeros(count, dtype=bool)
    views = unflatten(np.arange(count, dtype=np.float64), observation_size)
    for part in (p.strip() for p in trainable.split(",")):
        if part == "all":
            mask[:] = True
        elif part == "yaw_rate_command":
            mask[input_column(YAW_RATE_COMMAND_INDEX, hidden_size, observation_size)] = True
        elif part == "command_bias":
            mask[input_column(FORWARD_SPEED_INDEX, hidden_size, observation_size)] = True
        elif part in views:
            mask[views[part].astype(int).ravel()] = True
        else:
            raise ValueError(f"unknown trainable part {part!r}; choose from {', '.join(TRAINABLE_CHOICES)}")
    return mask


def layout_as_json(hidden_size: int = HIDDEN_SIZE, observation_size: int = OBSERVATION_SIZE) -> list:
    return [[name, list(shape)] for name, shape in policy_layout(hidden_size, observation_size)]


def unflatten(params: np.ndarray, observation_size: int = OBSERVATION_SIZE) -> dict[str, np.ndarray]:
    """Views of the flat vector (num_parameters(H, O),) as the named weight matrices, for ``observation_size``
    O; its length then says H."""
    params = np.asarray(params, dtype=np.float64)
    if params.ndim != 1:
        raise ValueError(f"policy parameters must be a flat vector, got shape {params.shape}")
    weights, start = {}, 0
    for name, shape in policy_layout(hidden_size_of(params.size, observation_size), observation_size):
        size = int(np.prod(shape))
        weights[name] = params[start : start + size].reshape(shape)
        start += size
    return weights


def grow_hidden(params: np.ndarray, hidden_size: int, observation_size: int = OBSERVATION_SIZE) -> np.ndarray:
    """``params`` with a GRU of ``hidden_size`` units (at least its own): every old weight where its unit now
    sits and the new units' weights zero, so that the grown policy's actions are bit for bit the old one's
    (a new unit's state stays zero: its update gate is one half and its candidate tanh(0)) until training
    moves them.  ValueError for a smaller size."""
    old = unflatten(params, observation_size)
    old_size = old["gru_hidden"].shape[1]
    if not old_size <= hidden_size <= MAX_HIDDEN_SIZE:
        raise ValueError(f"a policy's GRU can grow from its {old_size} units up to {MAX_HIDDEN_SIZE}, "
                         f"not to {hidden_size}")
    grown = np.zeros(num_parameters(hidden_size, observation_size))
    new = unflatten(grown, observation_size)  # views into ``grown``
    for gate in range(3):  # update, reset, candidate: each gate's rows are one block of hidden_size
        rows, old_rows = slice(gate * hidden_size, gate * hidden_size + old_size), slice(gate * old_size, (gate + 1) * old_size)
        new["gru_input"][rows] = old["gru_input"][old_rows]
        new["gru_hidden"][rows, :old_size] = old["gru_hidden"][old_rows]
    new["mlp_0"][:, :old_size] = old["mlp_0"][:, :old_size]
    new["mlp_0"][:, hidden_size:] = old["mlp_0"][:, old_size:]
    for name in ("mlp_1", "mlp_2"):
        new[name][:] = old[name]
    return grown


CONTACT_PRIOR_MEAN, CONTACT_PRIOR_VARIANCE = 0.5, 0.25  # a 0-or-1 value that is 1 half the time


def add_foot_contacts(params: np.ndarray, stats):
    """(params, stats) of a policy on the 43-value observation, reading the 47 values with foot contacts
    (``envs.observation``): the first MLP layer's weights on the four new inputs zero, so that it acts bit for
    bit as before until training moves them.  Their statistics are a trot's, a foot down half the time (mean
    0.5, variance 0.25, at the old count, which is large): normalised, a contact is then +-1 like every other
    input is about +-1, so that ARS's equal noise on every weight gives the new ones an equal say.  ValueError
    if the policy reads foot contacts already."""
    if stats.size != OBSERVATION_SIZE:
        raise ValueError(f"the policy reads {stats.size} observation values, not the {OBSERVATION_SIZE} without "
                         "foot contacts")
    old = unflatten(params)
    hidden_size, extra = old["gru_hidden"].shape[1], FOOT_CONTACT_SLICE.stop - OBSERVATION_SIZE
    wide = np.zeros(num_parameters(hidden_size, FOOT_CONTACT_SLICE.stop))
    new = unflatten(wide, FOOT_CONTACT_SLICE.stop)  # views into ``wide``
    for name in ("gru_input", "gru_hidden", "mlp_1", "mlp_2"):
        new[name][:] = old[name]
    new["mlp_0"][:, : hidden_size + OBSERVATION_SIZE] = old["mlp_0"]
    wide_stats = type(stats)(FOOT_CONTACT_SLICE.stop, stats.count,
                             np.concatenate([stats.mean, np.full(extra, CONTACT_PRIOR_MEAN)]),
                             np.concatenate([stats.m2, np.full(extra, CONTACT_PRIOR_VARIANCE * stats.count)]))
    return wide, wide_stats


try:  # the compiled step (setup.py); the NumPy one below gives the same bits, slower
    from policies import _forward
except ImportError:  # a source tree that was not built
    _forward = None
if _forward is not None and getattr(_forward, "MAX_OBS", 0) < FOOT_CONTACT_SLICE.stop:
    warnings.warn("policies/_forward was built from older source (no foot contacts): the NumPy step runs instead, "
                  "with the same results, slower; rebuild it with 'pip install -e .'", stacklevel=1)
    _forward = None


class GRUPolicy:
    """Acts from raw observations: normalise, GRU over the proprioceptive part, MLP.

    ``params`` (num_parameters(H, O),) and a normaliser with ``normalize(obs)`` and ``mean`` (O,): the
    observation size O is the normaliser's, and ``observation_size`` tells ``run_episode`` what the env gives;
    ``env_settings`` (``policies.files.env_settings_of`` a policy file's metadata) what else it must set.
    Call ``reset()`` at every episode start (zeroes the GRU state).  Every
    dot product adds its terms first to last, with no fused multiply-add, and
    tanh and exp are the C library's: an action has the same bits on every
    CPU (``policies/_forward.c``, or ``envs.portable_math`` without it).
    """

    def __init__(self, params: np.ndarray, normalizer, *, compiled: bool = True, env_settings: dict | None = None):
        self.observation_size = normalizer.mean.size  # what it reads: 43 values, or 47 with foot contacts
        self.env_settings = dict(env_settings or {})  # the controller it was trained with (policies.files)
        weights = unflatten(params, self.observation_size)
        self.hidden_size = hidden_size = weights["gru_hidden"].shape[1]
        self.normalizer = normalizer
        self.params = np.ascontiguousarray(params, dtype=np.float64)
        self.compiled = compiled and _forward is not None
        self.hidden = np.zeros(hidden_size)
        if self.compiled:  # the C step reads the flat vector; the transposes below are the NumPy step's
            return
        # Transposed weights for portable_math.matvec, which sums along the slow axis.
        self.gru_input_t = np.ascontiguousarray(weights["gru_input"].T)
        self.gru_hidden_gates_t = np.ascontiguousarray(weights["gru_hidden"][: 2 * hidden_size].T)
        self.gru_hidden_candidate_t = np.ascontiguousarray(weights["gru_hidden"][2 * hidden_size :].T)
        self.mlp_t = tuple(np.ascontiguousarray(weights[name].T) for name in ("mlp_0", "mlp_1", "mlp_2"))

    def reset(self) -> None:
        self.hidden = np.zeros(self.hidden_size)

    def act(self, observation: np.ndarray) -> np.ndarray:
        x = np.ascontiguousarray(self.normalizer.normalize(observation), dtype=np.float64)
        if self.compiled:
            action = np.empty(ACTION_SIZE)
            _forward.step(self.params, x, self.hidden, action)
            return action
        matvec, tanh = portable_math.matvec, portable_math.tanh
        h, size = self.hidden, self.hidden_size
        from_input = matvec(self.gru_input_t, x[:PROPRIOCEPTIVE_SIZE])
        gates = portable_math.sigmoid(from_input[: 2 * size] + matvec(self.gru_hidden_gates_t, h))
        update, reset = gates[:size], gates[size:]
        candidate = tanh(from_input[2 * size :] + matvec(self.gru_hidden_candidate_t, reset * h))
        h = (1.0 - update) * h + update * candidate
        self.hidden = h
        layer_0, layer_1, layer_2 = self.mlp_t
        y = tanh(matvec(layer_0, np.concatenate([h, x])))
        y = tanh(matvec(layer_1, y))
        return tanh(matvec(layer_2, y))
