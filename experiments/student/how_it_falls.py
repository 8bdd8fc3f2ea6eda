"""How the student falls on bumpy ground (issue 52's falls goal): over, sideways or on its nose, and on what
slope of the ground under it.

    python experiments/student/how_it_falls.py POLICY.npz [--episodes N] [--widen M] [--lower M] [--hard] \
        > results/student/how_it_falls/AGENT_widen_M.csv 2> results/student/how_it_falls/AGENT_widen_M.txt

The policy walks N (default 5) episodes on each of 4 terrain seeds of the hand-made set's bumpy
terrains (hills, steep_hills, rough_mix) and of the broad set's terrains whose hills amplitude (encoding value
4) is above 0.5, with the final test's env settings (foot friction drawn per episode, the heading loop on).
A row per fall: the step it came at, whether roll or pitch passed the 1-rad limit and its sign (a positive
PyBullet pitch is nose down), and the ground's own pitch and roll under the base then (from the height field
0.2 m ahead of and behind, left and right of it, in the world frame: the heading loop keeps the robot along +x),
as a mean over the last 0.5 s before the fall and at the step before it; and how long the body had leaned
more than 0.3 rad that way when it fell (lean_s: time a policy had to catch it). A summary to stderr.
With --hard, the hard set's 24 levels instead (its success beside: upright and at least 1 m).
With --widen M, every foot's target is M metres further out sideways than the policy asks, and with --lower M
M metres nearer its hip (the body that much lower): its y or z residual shifted, then clipped to the residual's
range as the env clips it. Would a wider or lower stance alone fall less?
"""
import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from envs import RESIDUAL_SCALE, A1TerrainEnv, nominal_feet  # noqa: E402
from poet.analysis.metrics import success  # noqa: E402
from poet.learner.rollout import run_episode  # noqa: E402
from policies import GRUPolicy, Normalizer, env_settings_of, load_policy  # noqa: E402
from terrains import broad_test_set, default_test_set, named_test_set  # noqa: E402

HALF_BASE_M, TERRAIN_SEEDS, LOOKBACK_STEPS = 0.2, 4, 30
LEAN_RAD = 0.3  # a tilt the gait does not reach on its own: where a fall's lean begins
BUMPY = ("hills", "steep_hills", "rough_mix")


class Pose:
    """After every step: the base's roll and pitch and the ground's under it (rad, the same sign convention)."""

    def __init__(self):
        self.rows = []

    def __call__(self, env, info):
        client = env.client
        position, orientation = client.getBasePositionAndOrientation(env.robot)
        roll, pitch, _ = client.getEulerFromQuaternion(orientation)
        x, y = position[0], position[1]
        front, back, left, right = env.terrain_height(
            np.array([x + HALF_BASE_M, x - HALF_BASE_M, x, x]), np.array([y, y, y + HALF_BASE_M, y - HALF_BASE_M]))
        # A ground rising ahead tilts a body resting on it nose up (negative pitch); rising to the left, a
        # positive roll (rotation about +x lifts +y).
        ground_pitch = -math.atan2(front - back, 2 * HALF_BASE_M)
        ground_roll = math.atan2(left - right, 2 * HALF_BASE_M)
        self.rows.append((roll, pitch, ground_roll, ground_pitch))


class Shifted:
    """The policy with every foot's target ``widen`` metres further out (action values 1, 4, 7, 10) and ``lower``
    metres nearer its hip (values 2, 5, 8, 11)."""

    def __init__(self, policy, *, widen: float = 0.0, lower: float = 0.0):
        self.policy, self.env_settings = policy, policy.env_settings
        outward = np.sign(nominal_feet()[:, 1])  # each leg's side: -1 right, +1 left
        self.widen, self.lower = outward * widen / RESIDUAL_SCALE[1], lower / RESIDUAL_SCALE[2]

    def reset(self) -> None:
        self.policy.reset()

    def act(self, observation: np.ndarray) -> np.ndarray:
        action = np.array(self.policy.act(observation), dtype=float)
        action[1:12:3] = np.clip(action[1:12:3] + self.widen, -1.0, 1.0)
        action[2:12:3] = np.clip(action[2:12:3] + self.lower, -1.0, 1.0)
        return action


def lean_seconds(angle: np.ndarray, dt: float) -> float:
    """How long the fall's tilt had stayed above LEAN_RAD (in its final direction) when the episode ended."""
    leaning = np.sign(angle[-1]) * angle > LEAN_RAD
    upright = np.flatnonzero(~leaning)
    return (len(angle) - 1 - (upright[-1] if len(upright) else -1)) * dt


def main(policy_path: str, episodes: int, widen: float, lower: float, hard: bool) -> None:
    params, stats, metadata = load_policy(policy_path)
    policy = GRUPolicy(params, Normalizer(stats), env_settings=env_settings_of(metadata))
    if widen or lower:
        policy = Shifted(policy, widen=widen, lower=lower)
    env = A1TerrainEnv(randomize_friction=True)
    if hard:
        terrains = [("hard", t) for t in named_test_set("hard")]
    else:
        terrains = [("handmade", t) for t in default_test_set() if t["name"] in BUMPY]
        terrains += [("broad", t) for t in broad_test_set() if t["encoding"][4] > 0.5]
    falls, counts = [], []
    try:
        for set_name, terrain in terrains:
            for k in range(TERRAIN_SEEDS):
                for index in range(episodes):
                    pose = Pose()
                    result = run_episode(env, policy, seed=k * episodes + index, observer=pose,
                                         options={"encoding": terrain["encoding"], "terrain_seed": terrain["seed"] + k})
                    counts.append({"set": set_name, "terrain": terrain["name"], "fell": result.fell,
                                   "distance_m": result.distance})
                    if not result.fell:
                        continue
                    poses = np.array(pose.rows)
                    roll, pitch = poses[-1, 0], poses[-1, 1]
                    by_pitch = abs(pitch) >= abs(roll)
                    recent = poses[-LOOKBACK_STEPS - 1:-1]
                    falls.append({
                        "set": set_name, "terrain": terrain["name"], "terrain_seed": terrain["seed"] + k,
                        "episode_seed": k * episodes + index, "step": result.steps, "distance_m": round(result.distance, 3),
                        "over": ("nose down" if pitch > 0 else "nose up") if by_pitch else "sideways",
                        "ground_pitch_recent": round(float(recent[:, 3].mean()), 3),
                        "ground_roll_recent": round(float(recent[:, 2].mean()), 3),
                        "ground_pitch_before": round(float(poses[-2, 3]), 3),
                        "ground_roll_before": round(float(poses[-2, 2]), 3),
                        "body_pitch_recent": round(float(recent[:, 1].mean()), 3),
                        "body_roll_recent": round(float(recent[:, 0].mean()), 3),
                        "lean_s": round(lean_seconds(poses[:, 1 if by_pitch else 0], env.dt), 3),
                    })
    finally:
        env.close()
    table = pd.DataFrame(falls)
    table.to_csv(sys.stdout, index=False)
    counts = pd.DataFrame(counts)
    counts["success"] = success(counts["distance_m"], counts["fell"])
    print(f"{len(table)} falls in {len(counts)} episodes", file=sys.stderr)
    print(counts.groupby("set")[["fell", "distance_m", "success"]].mean().round(3).to_string(), file=sys.stderr)
    if len(table):
        print(table["over"].value_counts().to_string(), file=sys.stderr)
        sizes = table.filter(like="_recent").abs().assign(over=table["over"], step=table["step"], lean_s=table["lean_s"])
        print("mean |angle| (rad) over the last 0.5 s, and the step of the fall:", file=sys.stderr)
        print(sizes.groupby("over").mean().round(3).to_string(), file=sys.stderr)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--widen", type=float, default=0.0)
    parser.add_argument("--lower", type=float, default=0.0)
    parser.add_argument("--hard", action="store_true")
    args = parser.parse_args()
    main(args.policy, args.episodes, args.widen, args.lower, args.hard)
