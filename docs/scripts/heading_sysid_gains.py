"""Issue 7, a negative result: steering gains along the estimated direction (heading_sysid.py first), on flat
ground, seeds 3000-3009: heading error, distance and falls for each gain and drift correction.
    python docs/scripts/heading_sysid_gains.py
"""
import sys, json, itertools
import numpy as np
from multiprocessing import Pool
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from heading_sysid import with_cols, yaws, params0, stats
data = np.load("outputs/heading_sysid_J.npz")
J = data["J"]; u = J / np.linalg.norm(J)
gain = np.linalg.norm(J) / 7.0 * np.pi / 180  # rad/s of yaw rate per unit bias along u
seeds = list(range(3000, 3010))
combos = [(k, d) for k in [0.0, 0.5, 1.0, 2.0, 4.0] for d in [0.0, 1.0]]
jobs = []
for k, d in combos:
    drift = np.radians(np.mean(data["base"])) / 7.0
    p = with_cols(-d * drift / gain * u, -k / gain * u)
    jobs.append((p, seeds))
with Pool(2) as pool:
    res = pool.map(yaws, jobs)
for (k, d), r in zip(combos, res):
    h = np.abs([x[0] for x in r]); dist = [x[1] for x in r]; falls = sum(x[2] for x in r)
    print(f"k={k} drift_cancel={d}: heading median {np.median(h):.1f} max {h.max():.1f} dist {np.mean(dist):.2f} falls {falls}")
