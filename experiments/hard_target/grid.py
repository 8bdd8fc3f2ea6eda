"""Where the pre-trained policy fails: its success on a grid of single-type terrains, through `poet evaluate`.

Writes grid_encodings.json (the grid), grid_episodes.json (`poet evaluate`'s output) and grid_success.csv
(success, distance and falls per cell). Success is the test sets' rule: no fall and at least 1 m.
usage: python experiments/hard_target/grid.py [--terrain-seeds 4]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd

HERE = Path(__file__).resolve().parents[2] / "results" / "hard_target"  # where the tables go
TYPES = {"mountains": 0, "steps": 2, "hills": 4, "stairs": 6}
HEIGHTS = (0.2, 0.4, 0.6, 0.8, 1.0)
WIDTHS = (0.25, 0.75)
SUCCESS_DISTANCE_M = 1.0


def grid() -> list[dict]:
    cells = []
    for name, first in TYPES.items():
        for height in HEIGHTS:
            for width in WIDTHS:
                encoding = [0.0] * 8
                encoding[first], encoding[first + 1] = height, width
                cells.append({"name": f"{name}_{height:.1f}_{width:.2f}", "encoding": encoding})
    return cells


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--terrain-seeds", type=int, default=4)
    args = parser.parse_args()
    (HERE / "grid_encodings.json").write_text(json.dumps({"terrains": grid()}, indent=1))
    done = subprocess.run(["poet", "evaluate", "--policy", "policies/pretrained/a1_flat.npz", "--encodings",
                           str(HERE / "grid_encodings.json"), "--terrain-seeds", str(args.terrain_seeds),
                           "--episodes", "1", "--json"], capture_output=True, text=True, check=True)
    (HERE / "grid_episodes.json").write_text(done.stdout)
    episodes = pd.DataFrame(json.loads(done.stdout)["episodes"])
    episodes["success"] = (~episodes["fell"].astype(bool)) & (episodes["distance_m"] >= SUCCESS_DISTANCE_M)
    table = episodes.groupby("terrain", sort=False).agg(success=("success", "mean"), distance_m=("distance_m", "mean"),
                                                       falls=("fell", "sum"), episodes=("fell", "size")).reset_index()
    table.to_csv(HERE / "grid_success.csv", index=False, float_format="%.3f")
    print(table.to_string(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
