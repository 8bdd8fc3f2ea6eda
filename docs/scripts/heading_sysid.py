"""Issue 7, a negative result: estimate d(final yaw)/d(first-layer bias) of the shipped policy on flat ground.

Finite differences (+-eps on each of the 64 weights on the cos input, i.e. a bias while the heading error is
small) over 4 episodes (seeds 2000-2003) each, both cores.  Writes outputs/heading_sysid_J.npz.
    python docs/scripts/heading_sysid.py [POLICY] [EPS]   # about 75 s here
See docs/pretraining-log.md (heading phase) for what it showed.
"""
import sys, json, time
import numpy as np
from multiprocessing import Pool
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[2]))
from policies.files import load_policy
from policies.network import GRUPolicy, unflatten, HIDDEN_SIZE
from policies.normalizer import Normalizer
from envs.observation import OBSERVATION_SLICES
from poet.rollout import run_episode

POLICY = sys.argv[1] if len(sys.argv) > 1 else "policies/pretrained/a1_flat.npz"
params0, stats, meta = load_policy(POLICY)
D = OBSERVATION_SLICES["target_direction"]
COS = HIDDEN_SIZE + D.start
SIN = COS + 1
_env = None

def env():
    global _env
    if _env is None:
        from envs import A1TerrainEnv
        _env = A1TerrainEnv(random_pushes=False, randomize_friction=True)
    return _env

def yaws(args):
    params, seeds = args
    pol = GRUPolicy(params, Normalizer(stats))
    out = []
    for s in seeds:
        r = run_episode(env(), pol, seed=int(s), options={"encoding": [0.0]*8, "terrain_seed": 0})
        out.append((r.final_heading_deg, r.distance, r.fell))
    return out

def with_cols(cos_col, sin_col, base=params0):
    p = base.copy()
    w = unflatten(p)["mlp_0"]
    w[:, COS] = cos_col
    w[:, SIN] = sin_col
    return p

if __name__ == "__main__":
    seeds = list(range(2000, 2004))
    w0 = unflatten(params0)["mlp_0"]
    c0, s0 = w0[:, COS].copy(), w0[:, SIN].copy()
    eps = float(sys.argv[2]) if len(sys.argv) > 2 else 0.05
    jobs = [(params0, seeds)]
    for i in range(64):
        for sign in (1, -1):
            c = c0.copy(); c[i] += sign * eps
            jobs.append((with_cols(c, s0), seeds))
    t = time.time()
    with Pool(2) as pool:
        res = pool.map(yaws, jobs)
    base = np.array([r[0] for r in res[0]])
    J = np.zeros(64)
    for i in range(64):
        plus = np.array([r[0] for r in res[1 + 2*i]]); minus = np.array([r[0] for r in res[2 + 2*i]])
        J[i] = np.mean(plus - minus) / (2 * eps)
    print("time", time.time() - t, "base yaw", base, file=sys.stderr)
    __import__("os").makedirs("outputs", exist_ok=True)
    np.savez("outputs/heading_sysid_J.npz", J=J, base=base, eps=eps)
    print(json.dumps({"base_final_yaw_deg": base.tolist(), "J_norm_deg_per_unit": float(np.linalg.norm(J)), "J": J.round(2).tolist()}))
