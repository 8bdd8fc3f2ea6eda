"""What a bigger GRU and the foot contacts cost: the policy's step and a whole 7-s episode on flat ground, for the
shipped policy grown to each hidden size and given the foot-contact inputs, timed in turns (variant by variant,
round by round) so that the machine's load falls on every variant alike; the medians, and each variant's episode
time as a ratio to the shipped policy's (8 units, no contacts).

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
from policies import PRETRAINED_FLAT, GRUPolicy, Normalizer, add_foot_contacts, grow_hidden, load_policy  # noqa: E402
from terrains import FLAT  # noqa: E402

ROUNDS, CALLS = 5, 5000
params, stats, _ = load_policy(PRETRAINED_FLAT)
variants = {f"gru_{size}": (grow_hidden(params, size), stats) for size in (8, 16, 32)}
variants["foot_contacts"] = add_foot_contacts(params, stats)
policies = {name: GRUPolicy(p, Normalizer(s)) for name, (p, s) in variants.items()}
env = A1TerrainEnv()
step_us, episode_s = {name: [] for name in policies}, {name: [] for name in policies}
for _ in range(ROUNDS):
    for name, policy in policies.items():
        observation = policy.normalizer.stats.mean.copy()
        step_us[name].append(1e6 * timeit.timeit(lambda: policy.act(observation), number=CALLS) / CALLS)
        start = time.perf_counter()
        run_episode(env, policy, seed=0, options={"encoding": FLAT, "terrain_seed": 0})  # contacts on for its policy
        episode_s[name].append(time.perf_counter() - start)
print("variant,hidden_size,observation_size,parameters,policy_step_us,episode_s,episode_ratio_to_gru_8")
base = statistics.median(episode_s["gru_8"])
for name, policy in policies.items():
    episode = statistics.median(episode_s[name])
    print(f"{name},{policy.hidden_size},{policy.observation_size},{policy.params.size},"
          f"{statistics.median(step_us[name]):.2f},{episode:.3f},{episode / base:.3f}")
