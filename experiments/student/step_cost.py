"""What a bigger GRU costs: the policy's step and a whole 7-s episode on flat ground, for the shipped policy
grown to each hidden size, timed in turns (size by size, round by round) so that the machine's load falls on
every size alike; the medians, and each size's time as a ratio to the 8-unit policy's.

    python experiments/student/step_cost.py > results/student/step_cost.csv
"""
import statistics
import sys
import time
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from envs import A1TerrainEnv  # noqa: E402
from poet.learner.rollout import run_episode  # noqa: E402
from policies import PRETRAINED_FLAT, GRUPolicy, Normalizer, grow_hidden, load_policy  # noqa: E402
from terrains import FLAT  # noqa: E402

SIZES, ROUNDS, CALLS = (8, 16, 32), 5, 5000
params, stats, _ = load_policy(PRETRAINED_FLAT)
policies = {size: GRUPolicy(grow_hidden(params, size), Normalizer(stats)) for size in SIZES}
env = A1TerrainEnv()
observation = stats.mean.copy()
step_us, episode_s = {size: [] for size in SIZES}, {size: [] for size in SIZES}
for _ in range(ROUNDS):
    for size, policy in policies.items():
        step_us[size].append(1e6 * timeit.timeit(lambda: policy.act(observation), number=CALLS) / CALLS)
        start = time.perf_counter()
        run_episode(env, policy, seed=0, options={"encoding": FLAT, "terrain_seed": 0})
        episode_s[size].append(time.perf_counter() - start)
print("hidden_size,parameters,policy_step_us,episode_s,episode_ratio_to_8")
base = statistics.median(episode_s[8])
for size, policy in policies.items():
    episode = statistics.median(episode_s[size])
    print(f"{size},{policy.params.size},{statistics.median(step_us[size]):.2f},{episode:.3f},{episode / base:.3f}")
