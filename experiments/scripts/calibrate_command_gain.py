"""Issue 19: calibrate the policy's gain on its yaw-rate command input.

The turning policy answers a constant command w with a yaw rate of about 0.65 w (it turns at 0.33 rad/s
when told 0.5, and at 0.48 when told 0.7).  Scaling the first MLP layer's 64 weights on the command input
by s makes it act on s * w, exactly: at a zero command nothing changes.  For each s in SCALES this script
measures, on the selection seeds 1000-1009 (not the bench's 0-9), the mean |mean yaw rate - w| at
w = -0.5, -0.25, 0.25, 0.5 with the heading loop off, and the final heading error on flat ground with the
loop on; it picks the s with the smallest mean tracking error over the four rates and writes that policy
to OUT with the step in its metadata chain.  It writes its table to CSV.  Deterministic.
    python experiments/scripts/calibrate_command_gain.py SOURCE.npz OUT.npz CSV [SCALES_JSON]
"""
import json
import sys
import tempfile
from multiprocessing import Pool
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

RATES = (-0.5, -0.25, 0.25, 0.5)
SEED, EPISODES = 1000, 10


def scaled(params, scale):
    from envs import YAW_RATE_COMMAND_INDEX
    from policies import input_column
    params = params.copy()
    params[input_column(YAW_RATE_COMMAND_INDEX)] *= scale
    return params


def measure(args):
    source, scale = args
    from poet.commands.evaluate import evaluate_policy_file
    from policies import load_policy, save_policy
    from terrains import FLAT
    params, stats, meta = load_policy(source)
    flat = [{"name": "flat", "encoding": list(FLAT), "seed": 0}]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "scaled.npz"
        save_policy(path, scaled(params, scale), stats, {"kind": "calibration candidate"})
        row = {"scale": scale}
        for rate in RATES:
            rows = evaluate_policy_file(path, flat, episodes=EPISODES, seed=SEED, heading_gain=0.0, yaw_rate=rate)["episodes"]
            row[f"mean_yaw_rate_{rate:+.2f}"] = round(float(np.mean([r["mean_yaw_rate"] for r in rows])), 4)
            row[f"error_{rate:+.2f}"] = round(float(np.mean([abs(r["mean_yaw_rate"] - rate) for r in rows])), 4)
            row[f"falls_{rate:+.2f}"] = int(sum(r["fell"] for r in rows))
        loop = evaluate_policy_file(path, flat, episodes=EPISODES, seed=SEED)["summary"]
        row.update(loop_distance_m=loop["mean_distance_m"], loop_falls=loop["falls"],
                   loop_median_abs_heading_deg=loop["median_abs_heading_deg"],
                   loop_max_abs_heading_deg=loop["max_abs_heading_deg"])
    row["mean_error"] = round(float(np.mean([row[f"error_{rate:+.2f}"] for rate in RATES])), 4)
    print(json.dumps(row), flush=True)
    return row


if __name__ == "__main__":
    import pandas as pd

    from policies import load_policy, save_policy
    source, out, csv = sys.argv[1], sys.argv[2], sys.argv[3]
    scales = json.loads(sys.argv[4]) if len(sys.argv) > 4 else [1.0, 1.2, 1.4, 1.6, 1.8]
    with Pool(2) as pool:
        table = pd.DataFrame(pool.map(measure, [(source, float(s)) for s in scales]))
    table.to_csv(csv, index=False)
    best = float(table.loc[table["mean_error"].idxmin(), "scale"])
    params, stats, meta = load_policy(source)
    save_policy(out, scaled(params, best), stats, {
        "kind": "command gain calibration", "trained_by": "experiments/scripts/calibrate_command_gain.py",
        "yaw_rate_command_scale": best, "selection": {"seeds": [SEED, SEED + EPISODES - 1], "rates": list(RATES),
                                                      "scales": scales, "table": csv},
        "init_policy": {"path": source, "metadata": meta}})
    print("chose scale", best, "wrote", out)
