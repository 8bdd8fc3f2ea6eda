"""The A1 walking environment: PMTG control over procedurally generated terrain.

``A1TerrainEnv`` follows the Gymnasium API.

Action space: ``Box(-1, 1, (16,))``.  Values 0-11 are foot-position residuals
per leg (FR, FL, RR, RL) and axis (x, y, z), scaled to +-0.12 m in x and
+-0.10 m in y and z and added to the trajectory generators' targets (each foot
under its hip, or ``stance_widening`` m further out sideways; default 0); values
12-15 are per-leg frequency offsets scaled to +-0.5 Hz around 1.25 Hz.
Out-of-range values are clipped; a NaN or inf action ends the episode as a
fall with zero reward.

Observation space: ``Box(-inf, inf, (43,))``, laid out in
``envs.observation`` (version ``OBSERVATION_VERSION``): joint angles and
velocities, roll, pitch and body rates (the 29 proprioceptive values), phase
features, body-frame base velocity and the command (forward, sideways, yaw
rate), whose yaw rate is what the policy is told to turn at.
With ``foot_contacts`` (off by default) ``Box(-inf, inf, (47,))``: the same 43 values and then each foot's
contact, 1 or 0 (layout ``a1-pmtg-obs-v3-contacts``; ``observation_version`` says which).

Commands and heading (``envs.commands``): with ``heading_gain`` > 0 (the
default) the heading loop holds ``target_heading`` (rad, world frame,
default 0 = +x): every action's yaw-rate command is clip(-heading_gain *
heading error, +-``max_yaw_rate_command``).  With ``heading_gain`` 0 the
command is the constant ``yaw_rate_command`` and the commanded path's heading
turns at that rate from ``target_heading``.  With ``turn_probability`` or
``loop_probability`` > 0 (training) each episode draws its mode from the
seed: a constant rate from U(-``max_turn_rate``, ``max_turn_rate``), the
heading loop, or straight; the loop-off modes' path then starts along the
start yaw.  The robot starts facing yaw 0, or the ``yaw`` reset option, or a
yaw drawn from U(-``start_yaw_range``, ``start_yaw_range``).
``info["heading_error"]`` is the signed yaw minus the commanded heading,
wrapped to [-pi, pi) (``info["unwrapped_heading_error"]`` without the
wrap); ``info["yaw"]`` the base yaw unwrapped (rad, so that turns are
counted whole); ``info["yaw_rate_command"]`` the command of the last action
and ``info["command_mode"]`` the episode's mode ("loop", "turn" or
"straight"); ``info["distance"]`` the displacement along the commanded
heading (along world x by default), summed along the path when it turns.

Reward: per action, the sum of named parts returned in ``info["reward_parts"]``
(``reward="thesis"``, the default, is equation 4.1 with its yaw-rate term
tracking the command; ``"energy"`` is the
energy-minimisation reward; see ``envs.rewards``).  After every step
``info["power_w"]`` is the joints' mechanical power (W): the sum over joints
of |torque x joint velocity|, averaged over the step's physics steps.

Episode end: ``terminated`` when |roll| or |pitch| exceeds 1 rad (a fall) or
the action is not finite; ``truncated`` after ``max_steps`` actions (420 =
7 s at 60 Hz).  Physics runs at 240 Hz with a PD torque loop on every
physics step.

Randomness: everything random in an episode (pushes, foot friction and, when
``terrain_seed`` is None, the terrain) is drawn from the seed given to
``reset``, so the same seed and actions give the same trajectory.

Pushes on the base: ``random_pushes`` adds N(0, ``push_std``) N per axis at
every action; ``push_force``/``push_time`` one push along ``push_direction``
for one physics step (the thesis's strong-push test); with
``strong_push_probability`` p an episode gets, with probability p, one
sideways push of ``strong_push_force`` at a random time (for training).
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import sys
import time

import gymnasium
import numpy as np


@contextlib.contextmanager
def _quiet_stdout():
    """Silence what PyBullet's C code prints to stdout (build time, argv), which would corrupt --json output."""
    try:
        fd = os.dup(1)
    except OSError:  # no stdout to protect
        yield
        return
    try:
        sys.stdout.flush()
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            yield
            _LIBC and _LIBC.fflush(None)  # C stdio buffers what it printed: drop it now
    finally:
        os.dup2(fd, 1)
        os.close(fd)


def _load_libc():
    try:
        return ctypes.CDLL(None)
    except OSError:
        return None


_LIBC = _load_libc()
if _LIBC is not None and hasattr(_LIBC, "mallopt"):
    # A heightfield swap makes PyBullet build ~14 MB of triangle arrays; with
    # glibc's defaults each goes through mmap and page faults.  Keeping such
    # blocks in the heap makes a swap ~25% faster and keeps its time steady.
    _M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
    _LIBC.mallopt(_M_MMAP_THRESHOLD, 32 * 1024 * 1024)
    _LIBC.mallopt(_M_TRIM_THRESHOLD, 256 * 1024 * 1024)


with _quiet_stdout():
    # PyBullet prints its build time to stderr on import: keep it off the user's terminal.
    _stderr = os.dup(2)
    try:
        with open(os.devnull, "w") as _devnull:
            os.dup2(_devnull.fileno(), 2)
            import pybullet
            import pybullet_data
            from pybullet_utils import bullet_client
    finally:
        os.dup2(_stderr, 2)
        os.close(_stderr)

from envs import a1
from envs.commands import (
    HEADING_GAIN,
    MAX_YAW_RATE_COMMAND,
    check_command_settings,
    command_inputs,
    draw_command,
    heading_loop_command,
)
from envs.errors import EnvSettingsError
from envs.kinematics import inverse_kinematics
from envs.observation import (
    ACTION_SIZE,
    OBSERVATION_SLICES,
    observation_size,
    observation_version_of,
    wrap_angle,
)
from envs.pmtg import TrajectoryGenerators
from envs.portable_math import rotate_transposed
from envs.rewards import REWARDS
from terrains import CELL_SIZE, COLS, FLAT, ROWS, TerrainCache, validate_encoding

FALL_ANGLE = 1.0  # rad, roll or pitch
# Every heightfield given to PyBullet spans at most [-HEIGHT_BOUND, HEIGHT_BOUND].
# The shape is first created with exactly that range, because PyBullet keeps
# the first heightfield's height range (its bounding box and centre) when
# data is swapped in place; without this a taller swapped-in terrain lies
# outside the box and the robot falls through it.
HEIGHT_BOUND = 2.0
PUSH_STD = 30.0  # N, per axis
_COMMAND = OBSERVATION_SLICES["command"]


class A1TerrainEnv(gymnasium.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": a1.POLICY_HZ}

    def __init__(
        self,
        *,
        encoding=FLAT,
        terrain_seed: int | None = 0,
        reward: str = "thesis",
        random_pushes: bool = False,
        push_std: float = PUSH_STD,
        randomize_friction: bool = False,
        friction_range: tuple[float, float] = (0.4, 0.8),
        foot_friction: float = a1.FOOT_FRICTION,
        push_force: float | None = None,
        push_time: float | None = None,
        push_direction=(0.0, 1.0, 0.0),
        strong_push_probability: float = 0.0,
        strong_push_force: float = 4000.0,
        payload: float = 0.0,
        target_heading: float = 0.0,
        start_yaw_range: float = 0.0,
        heading_gain: float = HEADING_GAIN,
        max_yaw_rate_command: float = MAX_YAW_RATE_COMMAND,
        yaw_rate_command: float = 0.0,
        turn_probability: float = 0.0,
        loop_probability: float = 0.0,
        max_turn_rate: float = 0.5,
        max_steps: int = a1.EPISODE_STEPS,
        foot_contacts: bool = False,
        stance_widening: float = 0.0,
        terrain_cache_size: int = 64,
        render_mode: str | None = None,
    ):
        if reward not in REWARDS:
            raise EnvSettingsError(f"unknown reward {reward!r}; choose from {sorted(REWARDS)}")
        if render_mode not in (None, "rgb_array"):
            raise EnvSettingsError(f"unknown render mode {render_mode!r}")
        if (push_force is None) != (push_time is None):
            raise EnvSettingsError("push_force and push_time go together")
        self.encoding = validate_encoding(encoding)
        self.terrain_seed = terrain_seed
        self.reward_name = reward
        self._reward_fn = REWARDS[reward]
        self.random_pushes = random_pushes
        self.push_std = push_std
        self.randomize_friction = randomize_friction
        self.friction_range = friction_range
        self.foot_friction = foot_friction
        self.push_force = push_force
        self.push_time = push_time
        self.push_direction = np.asarray(push_direction, dtype=np.float64)
        self.strong_push_probability = strong_push_probability
        self.strong_push_force = strong_push_force
        self.payload = payload
        self.target_heading = float(target_heading)
        self.start_yaw_range = float(start_yaw_range)
        self.heading_gain = float(heading_gain)
        self.max_yaw_rate_command = float(max_yaw_rate_command)
        self.yaw_rate_command = float(yaw_rate_command)
        self.turn_probability = float(turn_probability)
        self.loop_probability = float(loop_probability)
        self.max_turn_rate = float(max_turn_rate)
        self._check_commands()
        self.max_steps = max_steps
        self.render_mode = render_mode

        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (ACTION_SIZE,), dtype=np.float32)
        self.foot_contacts = bool(foot_contacts)
        self._set_observation_space()

        self.terrain_cache = TerrainCache(capacity=terrain_cache_size)
        self.dt = 1.0 / a1.POLICY_HZ
        self.stance_widening = stance_widening
        self._make_generators()
        self._build_simulation()
        self._terrain_key = None
        self._heights = None
        self.terrain_switch_seconds = 0.0

    SETTINGS = (
        "reward", "random_pushes", "push_std", "randomize_friction", "friction_range", "foot_friction",
        "push_force", "push_time", "push_direction", "strong_push_probability",
        "strong_push_force", "payload", "target_heading", "start_yaw_range", "heading_gain",
        "max_yaw_rate_command", "yaw_rate_command", "turn_probability", "loop_probability", "max_turn_rate",
        "max_steps", "foot_contacts", "stance_widening",
    )

    def _set_observation_space(self) -> None:
        size = observation_size(self.foot_contacts)
        if getattr(self, "observation_space", None) is None or self.observation_space.shape != (size,):
            # Rebuilt only on a change: ``configure`` runs before every worker episode.
            self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (size,), dtype=np.float32)
            self.observation_version = observation_version_of(size)

    def _make_generators(self) -> None:
        try:
            self.tg = TrajectoryGenerators(self.dt, stance_widening=self.stance_widening)
        except (TypeError, ValueError) as error:
            if hasattr(self, "tg"):  # a configure() that fails changes nothing
                self.stance_widening = self.tg.stance_widening
            raise EnvSettingsError(str(error)) from None
        self.stance_widening = self.tg.stance_widening
        self.nominal_angles = inverse_kinematics(self.tg.nominal).ravel()  # the joints the robot starts on

    def _check_commands(self) -> None:
        check_command_settings(heading_gain=self.heading_gain, turn_probability=self.turn_probability,
                               loop_probability=self.loop_probability, max_turn_rate=self.max_turn_rate,
                               max_yaw_rate_command=self.max_yaw_rate_command)
        if not math.isfinite(self.yaw_rate_command):
            raise EnvSettingsError("yaw_rate_command must be finite")

    def configure(self, **settings) -> None:
        """Change episode settings (any of ``SETTINGS``) for the next ``reset``, without rebuilding.

        Lets one simulation (and its terrain cache) serve training and
        evaluation episodes with different randomisation.
        """
        unknown = set(settings) - set(self.SETTINGS)
        if unknown:
            raise EnvSettingsError(f"unknown env settings {sorted(unknown)}")
        if "reward" in settings:
            if settings["reward"] not in REWARDS:
                raise EnvSettingsError(f"unknown reward {settings['reward']!r}; choose from {sorted(REWARDS)}")
            self.reward_name = settings["reward"]
            self._reward_fn = REWARDS[self.reward_name]
        for name, value in settings.items():
            if name == "push_direction":
                value = np.asarray(value, dtype=np.float64)
            if name != "reward":
                setattr(self, name, value)
        if (self.push_force is None) != (self.push_time is None):
            raise EnvSettingsError("push_force and push_time go together")
        for name in ("heading_gain", "max_yaw_rate_command", "yaw_rate_command", "turn_probability",
                     "loop_probability", "max_turn_rate"):
            setattr(self, name, float(getattr(self, name)))
        self.foot_contacts = bool(self.foot_contacts)
        self._set_observation_space()
        if self.stance_widening != self.tg.stance_widening:
            self._make_generators()
        self._check_commands()

    # ----------------------------------------------------------------- set-up
    def _build_simulation(self) -> None:
        with _quiet_stdout():
            self.client = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
        c = self.client
        c.setAdditionalSearchPath(pybullet_data.getDataPath())
        c.setGravity(0, 0, -9.81)
        c.setTimeStep(1.0 / a1.PHYSICS_HZ)
        c.setPhysicsEngineParameter(deterministicOverlappingPairs=1)

        anchored = np.zeros((ROWS, COLS), dtype=np.float32)
        anchored[0, 0], anchored[-1, -1] = -HEIGHT_BOUND, HEIGHT_BOUND
        self._terrain_shape = c.createCollisionShape(
            pybullet.GEOM_HEIGHTFIELD,
            meshScale=[CELL_SIZE, CELL_SIZE, 1.0],
            heightfieldData=anchored.ravel().tolist(),
            numHeightfieldRows=COLS,
            numHeightfieldColumns=ROWS,
        )
        self.terrain_body = c.createMultiBody(0, self._terrain_shape, basePosition=[0, 0, 0])
        c.changeDynamics(self.terrain_body, -1, lateralFriction=a1.TERRAIN_FRICTION)
        c.changeVisualShape(self.terrain_body, -1, rgbaColor=[0.55, 0.6, 0.5, 1])

        self.robot = c.loadURDF(a1.URDF_PATH, [0, 0, 0.4], useFixedBase=False)
        names = {c.getJointInfo(self.robot, j)[1].decode(): j for j in range(c.getNumJoints(self.robot))}
        links = {c.getJointInfo(self.robot, j)[12].decode(): j for j in range(c.getNumJoints(self.robot))}
        self.joint_ids = [names[name] for name in a1.JOINT_NAMES]
        self.toe_ids = [links[name] for name in a1.TOE_LINK_NAMES]
        # Torque control needs the default velocity motors switched off.
        c.setJointMotorControlArray(
            self.robot, self.joint_ids, pybullet.VELOCITY_CONTROL, forces=[0.0] * a1.NUM_JOINTS
        )
        self.base_mass = c.getDynamicsInfo(self.robot, -1)[0]
        self._cid = c._client  # raw pybullet calls in the hot loop skip bullet_client's per-call wrapper
        self._state_id = None

    def set_terrain(self, encoding, seed: int) -> None:
        """Swap the terrain in place (no rebuild); a cached (encoding, seed) costs one swap."""
        key = TerrainCache.key(encoding, seed)
        if key == self._terrain_key:
            return
        started = time.perf_counter()
        heights = self.terrain_cache.get(encoding, seed)
        if float(np.abs(heights).max()) >= HEIGHT_BOUND:
            raise ValueError(f"terrain heights exceed +-{HEIGHT_BOUND} m")
        self.client.createCollisionShape(
            pybullet.GEOM_HEIGHTFIELD,
            meshScale=[CELL_SIZE, CELL_SIZE, 1.0],
            heightfieldData=heights.ravel().tolist(),
            numHeightfieldRows=COLS,
            numHeightfieldColumns=ROWS,
            replaceHeightfieldIndex=self._terrain_shape,
        )
        self._terrain_key = key
        self._heights = heights
        self.terrain_switch_seconds += time.perf_counter() - started  # generation (on a cache miss) and swap

    def terrain_height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Heightfield value (m) of the grid point nearest to world (x, y)."""
        col = np.clip(np.rint(np.asarray(x) / CELL_SIZE + (COLS - 1) / 2), 0, COLS - 1).astype(int)
        row = np.clip(np.rint(np.asarray(y) / CELL_SIZE + (ROWS - 1) / 2), 0, ROWS - 1).astype(int)
        return self._heights[row, col]

    def _spawn_height(self) -> float:
        half_x, half_y = a1.SPAWN_FOOTPRINT
        if self.start_yaw != 0.0:  # a turned robot stands on a turned footprint: take a square that holds it
            half_x = half_y = math.hypot(half_x, half_y)
        cols = slice(int((COLS - 1) / 2 - half_x / CELL_SIZE), int((COLS - 1) / 2 + half_x / CELL_SIZE) + 2)
        rows = slice(int((ROWS - 1) / 2 - half_y / CELL_SIZE), int((ROWS - 1) / 2 + half_y / CELL_SIZE) + 2)
        return float(self._heights[rows, cols].max())

    # ----------------------------------------------------------------- episode
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"encoding", "terrain_seed", "foot_friction", "yaw"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}")
        rng = self.np_random
        if "encoding" in options:
            self.encoding = validate_encoding(options["encoding"])
        terrain_seed = options.get("terrain_seed", self.terrain_seed)
        if terrain_seed is None:
            terrain_seed = int(rng.integers(0, 2**31))
        self.set_terrain(self.encoding, int(terrain_seed))

        friction = options.get("foot_friction")
        if friction is None:
            friction = rng.uniform(*self.friction_range) if self.randomize_friction else self.foot_friction
        self.episode_friction = float(friction)
        self._pushes = (
            rng.normal(0.0, self.push_std, size=(self.max_steps, 3)) if self.random_pushes else None
        )
        self._push_step, self._strong_push = None, None
        if self.push_time is not None:
            self._push_step = int(round(self.push_time * a1.PHYSICS_HZ))
            self._strong_push = self.push_force * self.push_direction
        elif self.strong_push_probability > 0 and rng.random() < self.strong_push_probability:
            # Training for the strong-push test: one sideways kick at a random
            # time, left or right, at least 1 s from either end of the episode.
            episode_s = self.max_steps / a1.POLICY_HZ
            self._push_step = int(round(rng.uniform(1.0, max(1.0, episode_s - 1.0)) * a1.PHYSICS_HZ))
            self._strong_push = self.strong_push_force * np.array([0.0, rng.choice((-1.0, 1.0)), 0.0])
        # Drawn last and only when asked for, so episodes without it keep the
        # random streams (and trajectories) they had before.
        yaw = options.get("yaw")
        if yaw is None:
            yaw = rng.uniform(-self.start_yaw_range, self.start_yaw_range) if self.start_yaw_range > 0 else 0.0
        self.start_yaw = float(yaw)
        # The episode's command: the settings' own, or (training) a draw made
        # after every other one, so that episodes without it keep their streams.
        mode = "loop" if self.heading_gain > 0 else ("turn" if self.yaw_rate_command != 0 else "straight")
        rate, self._path_start = (0.0 if mode == "loop" else self.yaw_rate_command), self.target_heading
        if self.turn_probability > 0 or self.loop_probability > 0:
            mode, rate = draw_command(rng, turn_probability=self.turn_probability,
                                      loop_probability=self.loop_probability, max_turn_rate=self.max_turn_rate)
            if mode != "loop":
                self._path_start = self.start_yaw  # a commanded path starts the way the robot faces
        self.command_mode, self._constant_rate = mode, float(rate)

        c = self.client
        # Clear the contact manifolds (and their warm-start impulses) left by
        # the last episode: lift the robot clear of the terrain and let the
        # broadphase drop the pairs.  Without this an episode depends on the
        # one before it.
        c.resetBasePositionAndOrientation(self.robot, [0.0, 0.0, HEIGHT_BOUND + 10.0], [0, 0, 0, 1])
        c.performCollisionDetection()
        for toe in self.toe_ids:
            c.changeDynamics(self.robot, toe, lateralFriction=self.episode_friction)
        c.changeDynamics(self.robot, -1, mass=self.base_mass + self.payload)
        start = [0.0, 0.0, self._spawn_height() - a1.STANCE_HEIGHT + a1.FOOT_CONTACT_RADIUS + a1.SPAWN_CLEARANCE]
        c.resetBasePositionAndOrientation(self.robot, start, c.getQuaternionFromEuler([0.0, 0.0, self.start_yaw]))
        c.resetBaseVelocity(self.robot, [0, 0, 0], [0, 0, 0])
        for joint, angle in zip(self.joint_ids, self.nominal_angles):
            c.resetJointState(self.robot, joint, angle, 0.0)

        self.tg.reset()
        self.steps = 0
        self.physics_step_count = 0
        self.start_position = np.array(start)
        self._previous_position = np.array(start)
        self._targets = (self.tg.nominal,) * 3  # this and the two previous foot targets
        self.fell = False
        self.kicked = False  # the strong push has come (a level's score leaves such episodes out)
        self.yaw, self._path_distance = self.start_yaw, 0.0
        observation, _ = self._observe(np.zeros(3))
        return observation, self._info({})

    def pd_physics_step(self, joint_targets: np.ndarray, push: np.ndarray | None = None) -> tuple[float, float]:
        """One 240 Hz step of the PD loop towards ``joint_targets`` (12,); returns (sum |tau|, sum |tau qdot|)."""
        cid = self._cid
        states = pybullet.getJointStates(self.robot, self.joint_ids, physicsClientId=cid)
        angles = np.array([s[0] for s in states])
        velocities = np.array([s[1] for s in states])
        torques = a1.KP * (joint_targets - angles) - a1.KD * velocities
        torques = np.minimum(np.maximum(torques, -a1.MAX_TORQUE), a1.MAX_TORQUE)
        pybullet.setJointMotorControlArray(
            self.robot, self.joint_ids, pybullet.TORQUE_CONTROL, forces=torques, physicsClientId=cid
        )
        if push is not None:
            pybullet.applyExternalForce(self.robot, -1, push, (0.0, 0.0, 0.0), pybullet.LINK_FRAME, physicsClientId=cid)
        pybullet.stepSimulation(physicsClientId=cid)
        self.physics_step_count += 1
        return float(np.abs(torques).sum()), float(np.abs(torques * velocities).sum())

    def _push_at(self, orientation) -> np.ndarray | None:
        push = None
        if self._pushes is not None:
            push = self._pushes[self.steps]
        if self._push_step is not None and self.physics_step_count == self._push_step:
            push = self._strong_push if push is None else push + self._strong_push
            self.kicked = True
        if push is None:
            return None
        # Forces are given in the world frame; PyBullet's LINK_FRAME applies at the COM.
        return rotate_transposed(np.reshape(self.client.getMatrixFromQuaternion(orientation), (3, 3)), push)

    def step(self, action):
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (ACTION_SIZE,):
            raise ValueError(f"action must have shape ({ACTION_SIZE},), got {action.shape}")
        if not math.isfinite(float(action.sum())):  # a NaN or inf anywhere makes the sum non-finite
            self.fell = True
            observation, _ = self._observe(np.zeros(3))
            return observation, 0.0, True, False, self._info({"invalid_action": 0.0})
        action = np.minimum(np.maximum(action, -1.0), 1.0)  # np.clip costs ~7 us on 16 values
        command = self.yaw_rate_command_now  # the one the policy saw when it chose this action
        feet = self.tg.step(action)
        joint_targets = np.minimum(np.maximum(inverse_kinematics(feet).ravel(), a1.JOINT_LOWER), a1.JOINT_UPPER)
        self.joint_targets = joint_targets
        self._targets = (feet, self._targets[0], self._targets[1])

        torque_sum = power = 0.0
        needs_orientation = self._pushes is not None or self._push_step is not None
        for _ in range(a1.PHYSICS_STEPS_PER_ACTION):
            push = None
            if needs_orientation:
                orientation = self.client.getBasePositionAndOrientation(self.robot)[1]
                push = self._push_at(orientation)
            tau, watts = self.pd_physics_step(joint_targets, push)
            torque_sum += tau
            power += watts
        torque_sum /= a1.PHYSICS_STEPS_PER_ACTION
        power /= a1.PHYSICS_STEPS_PER_ACTION

        self.steps += 1
        observation, state = self._observe(*self._velocity_and_orientation())
        parts = self._reward_fn(
            state["velocity"], state["angular_velocity"], *self._targets, torque_sum, power, command
        )
        reward = float(sum(parts.values()))
        self.fell = abs(state["roll"]) > FALL_ANGLE or abs(state["pitch"]) > FALL_ANGLE
        truncated = self.steps >= self.max_steps and not self.fell
        info = self._info(parts)
        info["power_w"] = power  # mechanical power, sum over joints of |torque x velocity|, mean over the step
        return observation, reward, self.fell, truncated, info

    def _velocity_and_orientation(self):
        position, orientation = pybullet.getBasePositionAndOrientation(self.robot, physicsClientId=self._cid)
        position = np.asarray(position)
        step = position - self._previous_position
        if self._path_turns:  # along the turning path's heading
            heading = self.commanded_heading(self.steps - 0.5)
            self._path_distance += float(step[0] * math.cos(heading) + step[1] * math.sin(heading))
        displacement = step / self.dt
        self._previous_position = position
        return displacement, orientation

    def _observe(self, world_velocity: np.ndarray, orientation=None) -> tuple[np.ndarray, dict]:
        cid = self._cid
        if orientation is None:
            orientation = pybullet.getBasePositionAndOrientation(self.robot, physicsClientId=cid)[1]
        # getMatrixFromQuaternion gives R (body to world); body-frame vectors are R^T v, term by term (no BLAS).
        rotation = np.reshape(pybullet.getMatrixFromQuaternion(orientation), (3, 3))
        roll, pitch, yaw = pybullet.getEulerFromQuaternion(orientation)
        self.yaw += wrap_angle(yaw - self.yaw)  # unwrapped: a whole turn counts as 2 pi
        angular = rotate_transposed(rotation, pybullet.getBaseVelocity(self.robot, physicsClientId=cid)[1])
        velocity = rotate_transposed(rotation, world_velocity)
        states = pybullet.getJointStates(self.robot, self.joint_ids, physicsClientId=cid)
        observation = np.array(
            [s[0] for s in states]
            + [s[1] for s in states]
            + [roll, pitch, angular[0], angular[1], angular[2]]
            + [0.0] * 8
            + [velocity[0], velocity[1], velocity[2]]
            + [0.0] * 3,
            dtype=np.float32,
        )
        observation[29:37] = self.tg.features()
        self.unwrapped_heading_error = self.yaw - self.commanded_heading(self.steps)
        self.heading_error = wrap_angle(self.unwrapped_heading_error)
        if self.command_mode == "loop":
            self.yaw_rate_command_now = heading_loop_command(self.heading_error, gain=self.heading_gain,
                                                             max_rate=self.max_yaw_rate_command)
        else:
            self.yaw_rate_command_now = self._constant_rate
        observation[_COMMAND] = command_inputs(self.yaw_rate_command_now)
        if self.foot_contacts:
            observation = np.concatenate([observation, self._foot_contacts()])
        return observation, {"velocity": velocity, "angular_velocity": angular, "roll": roll, "pitch": pitch}

    def _foot_contacts(self) -> np.ndarray:
        """1 or 0 per foot (FR FL RR RL): whether its toe touches the terrain after the last physics step."""
        touching = {point[3] for point in pybullet.getContactPoints(self.robot, self.terrain_body,
                                                                     physicsClientId=self._cid)}
        return np.array([1.0 if toe in touching else 0.0 for toe in self.toe_ids], dtype=np.float32)

    @property
    def _path_turns(self) -> bool:
        """Whether the commanded heading turns (a constant non-zero command): distance is then summed along it."""
        return self.command_mode != "loop" and self._constant_rate != 0.0

    def commanded_heading(self, steps: float) -> float:
        """The heading (rad, world frame) the robot is told to face after ``steps`` actions: fixed, or turning."""
        if self.command_mode == "loop":
            return self.target_heading
        return self._path_start + self._constant_rate * steps * self.dt

    def _info(self, parts: dict) -> dict:
        position = self._previous_position
        if self._path_turns:
            distance = self._path_distance
        else:
            # Along the fixed heading; at heading 0 this is exactly the x displacement (cos 0 = 1, sin 0 = 0).
            heading, displacement = self.commanded_heading(0), position - self.start_position
            distance = float(displacement[0] * math.cos(heading) + displacement[1] * math.sin(heading))
        return {
            "base_position": position.copy(),
            "distance": distance,
            "heading_error": float(self.heading_error),
            "unwrapped_heading_error": float(self.unwrapped_heading_error),
            "yaw": float(self.yaw),
            "yaw_rate_command": float(self.yaw_rate_command_now),
            "command_mode": self.command_mode,
            "fell": bool(self.fell),
            "steps": self.steps,
            "reward_parts": parts,
            "foot_friction": self.episode_friction,
            "kicked": self.kicked,
        }

    # ----------------------------------------------------------------- pictures
    def render(self, width: int = 320, height: int = 240):
        """An RGB frame, uint8 (height, width, 3), from a camera following the robot."""
        c = self.client
        position = c.getBasePositionAndOrientation(self.robot)[0]
        view = c.computeViewMatrixFromYawPitchRoll(position, 1.0, 50.0, -25.0, 0.0, 2)
        projection = c.computeProjectionMatrixFOV(60.0, width / height, 0.05, 20.0)
        image = c.getCameraImage(width, height, view, projection, renderer=pybullet.ER_TINY_RENDERER)
        return np.asarray(image[2], dtype=np.uint8).reshape(height, width, 4)[:, :, :3]

    def close(self):
        if getattr(self, "client", None) is not None:
            try:
                self.client.disconnect()
            except pybullet.error:
                pass
            self.client = None
