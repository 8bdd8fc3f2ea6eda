"""The pre-trained policy's success on levels drawn uniformly from a region, through `poet evaluate`.

usage: python experiments/hard_target/region_check.py REGION.json [--levels 48] [--terrain-seeds 2] [--seed 0]
Prints success, mean distance and falls; writes REGION's name + _check.csv beside this script.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parents[2] / "results" / "hard_target"  # where the tables go


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("region")
    parser.add_argument("--levels", type=int, default=48)
    parser.add_argument("--terrain-seeds", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    region = json.loads(Path(args.region).read_text())
    low, high = np.array(region["low"]), np.array(region["high"])
    rng = np.random.default_rng(args.seed)
    terrains = [{"name": f"level_{i:02d}", "encoding": [float(v) for v in low + (high - low) * rng.random(8)],
                 "seed": 5000 + 10 * i} for i in range(args.levels)]
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as handle:
        json.dump({"terrains": terrains}, handle)
    done = subprocess.run(["poet", "evaluate", "--policy", "policies/pretrained/a1_flat.npz", "--encodings", handle.name,
                           "--terrain-seeds", str(args.terrain_seeds), "--episodes", "1", "--json"],
                          capture_output=True, text=True, check=True)
    episodes = pd.DataFrame(json.loads(done.stdout)["episodes"])
    episodes["success"] = (~episodes["fell"].astype(bool)) & (episodes["distance_m"] >= 1.0)
    name = region.get("name", Path(args.region).stem)
    episodes.to_csv(HERE / f"{name}_check.csv", index=False)
    print(f"{name}: {len(episodes)} episodes on {args.levels} levels: success {episodes['success'].mean():.3f}, "
          f"distance {episodes['distance_m'].mean():.3f} m, falls {int(episodes['fell'].sum())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
