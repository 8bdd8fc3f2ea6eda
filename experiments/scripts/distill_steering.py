"""Issue 19: teach the policy's own network to turn on command, by distilling a steering primitive into it.

Teacher: the no-steering policy plus the primitive of experiments/scripts/steering_primitive.py with coefficients
C (its action, clipped to [-1, 1]).  Data: EPISODES teacher episodes on flat ground as training draws them
(random pushes and friction, start yaw U(-0.5, 0.5); half turning at a constant rate from U(-0.6, 0.6), a
quarter with the heading loop, a quarter straight), episode seeds 50000 onwards.  Student: the same network,
GRU frozen (it sees no command), its three MLP layers fitted to the teacher's actions by Adam (lr 1e-3,
batch 256, EPOCHS epochs, L2 pull LAMBDA towards the start weights).  Deterministic: the same arguments
give the same file.
    python experiments/scripts/distill_steering.py C_JSON OUT.npz EPISODES EPOCHS LAMBDA
"""
import json
import sys
from multiprocessing import Pool
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import steering_primitive as search
from steering_primitive import primitive


def collect(args):
    c, seed = args
    from envs import A1TerrainEnv
    from poet.learner.rollout import run_episode
    from policies import GRUPolicy, Normalizer
    env = A1TerrainEnv(heading_gain=2.0, randomize_friction=True, random_pushes=True, start_yaw_range=0.5,
                       turn_probability=0.5, loop_probability=0.25, max_turn_rate=0.6)
    base = GRUPolicy(search._params, Normalizer(search._stats))
    rows = []
    class Teacher:
        def reset(self): base.reset()
        def act(self, obs):
            a = base.act(obs)  # updates base.hidden
            x = base.normalizer.normalize(obs)
            target = np.clip(a + (float(obs[42]) + c[0]) * primitive(c, obs), -1, 1)
            rows.append(np.concatenate([base.hidden, x, target]))
            return target
    r = run_episode(env, Teacher(), seed=seed)
    env.close()
    return np.array(rows), r.fell

def forward(W, X):
    y0 = np.tanh(X @ W[0].T); y1 = np.tanh(y0 @ W[1].T); a = np.tanh(y1 @ W[2].T)
    return y0, y1, a

if __name__ == '__main__':
    c = np.array(json.loads(sys.argv[1])); out = sys.argv[2]; episodes = int(sys.argv[3]); epochs = int(sys.argv[4])
    with Pool(2, initializer=search.init) as pool:
        res = pool.map(collect, [(c, 50000 + i) for i in range(episodes)])
    search.init()
    data = np.concatenate([r for r, f in res]); print('samples', len(data), 'teacher falls', sum(f for r, f in res), flush=True)
    from policies import load_policy, save_policy, unflatten
    params0 = search._params.copy()
    views = unflatten(params0.copy())
    W0 = [views['mlp_0'].copy(), views['mlp_1'].copy(), views['mlp_2'].copy()]
    W = [w.copy() for w in W0]
    X, T = data[:, :51], data[:, 51:]
    rng = np.random.default_rng(0)
    m = [np.zeros_like(w) for w in W]; v = [np.zeros_like(w) for w in W]
    lr, lam, batch, t = 1e-3, float(sys.argv[5]), 256, 0
    for epoch in range(epochs):
        order = rng.permutation(len(X))
        for i in range(0, len(X), batch):
            idx = order[i:i + batch]; x, target = X[idx], T[idx]
            y0, y1, a = forward(W, x)
            g_a = 2 * (a - target) / len(idx)
            g_z2 = g_a * (1 - a ** 2); g_W2 = g_z2.T @ y1
            g_y1 = g_z2 @ W[2]; g_z1 = g_y1 * (1 - y1 ** 2); g_W1 = g_z1.T @ y0
            g_y0 = g_z1 @ W[1]; g_z0 = g_y0 * (1 - y0 ** 2); g_W0 = g_z0.T @ x
            grads = [g_W0 + lam * (W[0] - W0[0]), g_W1 + lam * (W[1] - W0[1]), g_W2 + lam * (W[2] - W0[2])]
            t += 1
            for k in range(3):
                m[k] = 0.9 * m[k] + 0.1 * grads[k]; v[k] = 0.999 * v[k] + 0.001 * grads[k] ** 2
                W[k] -= lr * (m[k] / (1 - 0.9 ** t)) / (np.sqrt(v[k] / (1 - 0.999 ** t)) + 1e-8)
        _, _, a = forward(W, X); _, _, a0 = forward(W0, X)
        print('epoch', epoch, 'mse', round(float(((a - T) ** 2).mean()), 6), 'base mse', round(float(((a0 - T) ** 2).mean()), 6), flush=True)
    new = params0.copy(); nv = unflatten(new)
    nv['mlp_0'][:] = W[0]; nv['mlp_1'][:] = W[1]; nv['mlp_2'][:] = W[2]
    start = search.ROOT / 'policies/pretrained/a1_flat_no_steering.npz'
    _, stats, meta = load_policy(start)
    save_policy(out, new, stats, {
        "kind": "distilled", "trained_by": "experiments/scripts/distill_steering.py", "steering_primitive": c.tolist(),
        "config": {"episodes": episodes, "epochs": epochs, "lambda": lam, "first_seed": 50000},
        "init_policy": {"path": "policies/pretrained/a1_flat_no_steering.npz", "metadata": meta}})
    print('wrote', out)
