"""What pre-training and the curricula share in their configs: how training episodes are varied (pushes,
friction, the strong push, the starting yaw, the heading loop), the shaping of the objective ARS optimises,
ARS itself and the evaluation episodes.  ``PretrainConfig`` and ``CurriculumConfig`` are this with their own
settings added (and their own defaults where they differ); their keys in a config file stay flat."""

from __future__ import annotations

import dataclasses

import numpy as np

from envs.commands import HEADING_GAIN
from envs.observation import observation_size
from envs.pmtg import nominal_feet
from poet.learner.ars import ARSConfig
from poet.learner.rollout import Shaping
from policies.network import MAX_HIDDEN_SIZE, add_foot_contacts, grow_hidden, hidden_size_of
from policies.normalizer import RunningStats


@dataclasses.dataclass
class TrainingSettings:
    ars: ARSConfig = dataclasses.field(default_factory=ARSConfig)
    random_pushes: bool = True
    push_std: float = 30.0  # N per axis, at every action
    randomize_friction: bool = True
    # Probability that a training episode gets one strong sideways push (``strong_push_force`` N for one
    # physics step at a random time); evaluation episodes never have it.
    strong_push_probability: float = 0.0
    strong_push_force: float = 4000.0
    # Training episodes start facing a yaw drawn from U(-r, r) (rad); evaluation episodes start at 0.
    start_yaw_range: float = 0.0
    # The heading loop (envs.commands) in training and evaluation, holding the heading along +x; 0 = off.
    heading_gain: float = HEADING_GAIN
    # Shaping of the optimised objective (evaluation always reports the plain env reward too).
    fall_penalty: float = 2.0
    progress_weight: float = 10.0
    progress_cap: float = 2.5
    tilt_weight: float = 0.0  # per step, times roll^2 + pitch^2 (rad^2)
    heading_weight: float = 0.0  # per step, times 1 - cos(heading error)
    tracking_weight: float = 0.0  # per step, times max(0, 1 - |unwrapped heading error| / pi)
    eval_episodes: int = 2
    episode_steps: int = 420  # shorter only for tests
    # The policy's GRU units: 0 keeps the init policy's (8 for the shipped ones); more grows it
    # (policies.network.grow_hidden: the new units start silent, so training starts from the same gait).
    hidden_size: int = 0
    # Foot contacts in the observation (envs.observation: four more values, read by the MLP); an init policy
    # without them gets their inputs with zero weights (policies.network.add_foot_contacts: the same gait).
    foot_contacts: bool = False
    # Each foot's nominal position this far further out sideways (m; envs.pmtg.nominal_feet), in training and
    # evaluation; written into the policies trained so, which every evaluation of them then uses.
    stance_widening: float = 0.0

    def check_training_settings(self) -> None:
        """ValueError (one line) for a shared setting out of its range."""
        if self.push_std < 0 or self.strong_push_force < 0 or not 0 <= self.strong_push_probability <= 1:
            raise ValueError("push_std and strong_push_force must be at least 0, strong_push_probability in [0, 1]")
        if not 0.0 <= self.start_yaw_range <= 3.14159:
            raise ValueError("start_yaw_range must be in [0, pi]")
        if self.heading_gain < 0 or self.heading_weight < 0 or self.tracking_weight < 0:
            raise ValueError("heading_gain, heading_weight and tracking_weight must be at least 0")
        if self.eval_episodes < 1 or self.episode_steps < 1:
            raise ValueError("eval_episodes and episode_steps must be at least 1")
        nominal_feet(self.stance_widening)  # its own ValueError out of range
        if not 0 <= self.hidden_size <= MAX_HIDDEN_SIZE:
            raise ValueError(f"hidden_size must be 0 (the init policy's) or 1 to {MAX_HIDDEN_SIZE}")

    @property
    def observation_size(self) -> int:
        """The observation's size a policy trained with these settings reads."""
        return observation_size(self.foot_contacts)

    def fitted(self, params: np.ndarray, stats: RunningStats) -> tuple[np.ndarray, RunningStats]:
        """The init policy (``params``, ``stats``) as these settings train it: ``hidden_size`` GRU units (grown;
        as they are for 0 or their own size) and foot-contact inputs if ``foot_contacts`` (added with zero
        weights).  ValueError (one line) for fewer units than it has, or for a policy with foot contacts when
        the settings have none."""
        if stats.size != self.observation_size:
            if self.foot_contacts:
                params, stats = add_foot_contacts(params, stats)
            else:
                raise ValueError(f"the policy reads foot contacts ({stats.size} observation values); "
                                 "set foot_contacts to true to train it")
        if self.hidden_size not in (0, hidden_size_of(len(params), stats.size)):
            params = grow_hidden(params, self.hidden_size, stats.size)
        return params, stats

    def shaping(self, *, reward_shift: float = 0.0):
        """The objective's shaping (``poet.learner.rollout.Shaping``) these settings give."""
        return Shaping(fall_penalty=self.fall_penalty, reward_shift=reward_shift,
                       progress_weight=self.progress_weight, progress_cap=self.progress_cap,
                       tilt_weight=self.tilt_weight, heading_weight=self.heading_weight,
                       tracking_weight=self.tracking_weight)
