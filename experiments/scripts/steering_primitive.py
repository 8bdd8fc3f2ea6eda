"""Issue 19: a search for a steering primitive, the first step towards a policy that turns on command.

The no-steering policy (policies/pretrained/a1_flat_no_steering.npz) plus a phase-locked action term

    delta_a(t) = (w + c0) * P(phase),  w the yaw-rate command (rad/s),

P's x part SIDE * (c1 cos + c2 sin + c3) on each leg's x residual (SIDE = +1 right legs, -1 left) and its y
part FRONT * (c4 cos + c5 sin + c6) on each leg's y residual (FRONT = +1 front legs, -1 rear), cos and sin of
each leg's trajectory-generator phase.  ARS (V1-t, 6 directions, noise 0.15, step 0.08) on c in R^7 from
zero, scored on flat ground with the heading loop off at commands -0.5, 0, +0.5 (2 fresh seeds each per
iteration): -mean |yaw rate - command| - 0.9 x fall share + 0.05 x mean distance along the commanded path.
    python experiments/scripts/steering_primitive.py 25 6 2    # about 17 minutes on 2 cores; prints c per iteration
The distillation (experiments/scripts/distill_steering.py) then teaches this term to the policy's own network.
"""
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
from multiprocessing import Pool

SIDE = np.array([1., -1., 1., -1.]); FRONT = np.array([1., 1., -1., -1.])
_env = _base = None
def init():
    global _env, _base, _params, _stats
    from envs import A1TerrainEnv
    from policies import load_policy
    _params, _stats, _ = load_policy(ROOT / 'policies/pretrained/a1_flat_no_steering.npz')
    _env = A1TerrainEnv(heading_gain=0.0, randomize_friction=True)
def primitive(c, obs):
    ph = obs[29:37].reshape(4, 2); cs, sn = ph[:, 0], ph[:, 1]
    d = np.zeros(16)
    d[0:12:3] = SIDE * (c[1] * cs + c[2] * sn + c[3])
    d[1:12:3] = FRONT * (c[4] * cs + c[5] * sn + c[6])
    return d
class Steered:
    def __init__(self, c):
        from policies import GRUPolicy, Normalizer
        self.base = GRUPolicy(_params, Normalizer(_stats)); self.c = c
    def reset(self): self.base.reset()
    def act(self, obs):
        a = self.base.act(obs)
        return np.clip(a + (float(obs[42]) + self.c[0]) * primitive(self.c, obs), -1, 1)
def episode(args):
    c, w, seed = args
    from poet.learner.rollout import run_episode
    _env.configure(yaw_rate_command=w)
    r = run_episode(_env, Steered(np.asarray(c)), seed=seed)
    return r.mean_yaw_rate, r.fell, r.distance
RATES = (-0.5, 0.0, 0.5)
def score(results):
    err = np.mean([abs(y - w) for (y, f, d), w in results]); falls = sum(f for (y, f, d), w in results)
    dist = np.mean([d for (y, f, d), w in results])
    return -err - 0.15 * falls / len(results) * 6 + 0.05 * dist, err, falls, dist
if __name__ == '__main__':
    iters, ndir, seeds = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
    c = np.zeros(7); noise, step = 0.15, 0.08
    rng = np.random.default_rng(1)
    with Pool(2, initializer=init) as pool:
        for it in range(iters):
            deltas = rng.standard_normal((ndir, 7))
            jobs, index = [], []
            cands = [c] + [c + s * noise * d for d in deltas for s in (1, -1)]
            sd = [int(x) for x in rng.integers(0, 10**6, seeds)]
            for k, cand in enumerate(cands):
                for w in RATES:
                    for s in sd:
                        jobs.append((cand.tolist(), w, s)); index.append((k, w))
            out = pool.map(episode, jobs)
            per = {}
            for (k, w), o in zip(index, out):
                per.setdefault(k, []).append((o, w))
            scores = {k: score(v) for k, v in per.items()}
            rp = np.array([scores[1 + 2 * j][0] for j in range(ndir)]); rm = np.array([scores[2 + 2 * j][0] for j in range(ndir)])
            sigma = np.concatenate([rp, rm]).std() + 1e-8
            c = c + step / (ndir * sigma) * ((rp - rm)[:, None] * deltas).sum(0)
            s0 = scores[0]
            print(json.dumps({"it": it, "center_score": round(s0[0], 3), "err": round(s0[1], 3), "falls": s0[2],
                              "dist": round(s0[3], 2), "c": [round(x, 3) for x in c]}), flush=True)
