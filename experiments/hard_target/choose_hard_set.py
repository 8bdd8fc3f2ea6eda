"""The hard test set, chosen the No Regrets way (Rutherford et al. 2024): many fresh levels drawn from the hard
region, the hardest for the pre-trained policy chosen on one set of terrain and episode seeds, and shipped with
other terrain seeds, on which runs then score them with their own episode seeds. So the choice flatters nobody:
no agent is tested on the very episodes that made a level look hard.

usage: python experiments/hard_target/choose_hard_set.py [--draw 256] [--keep 24] [--seed 0] [--out runs/test_set_hard.json]
Levels i = 0..draw-1 are drawn uniformly from runs/region_hard.json with numpy's default_rng(seed); level i is
chosen on terrain seeds CHOOSE_SEED + 10 i + {0, 1} and episode seeds from EPISODE_SEED (`poet evaluate --seed`),
ranked by success (no fall, at least 1 m), then mean distance, then i; the file gives chosen level i the terrain
seed TEST_SEED + 10 i, and a test or `poet final-test` adds at most 9 to it.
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

ROOT = Path(__file__).resolve().parents[2]
CHOOSE_SEED, TEST_SEED, EPISODE_SEED = 30000, 60000, 9000
SUCCESS_DISTANCE_M = 1.0


def draw_levels(region: dict, count: int, seed: int) -> list[list[float]]:
    low, high = np.array(region["low"], dtype=np.float64), np.array(region["high"], dtype=np.float64)
    rng = np.random.default_rng(seed)
    return [[round(float(v), 4) for v in low + (high - low) * rng.random(8)] for _ in range(count)]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draw", type=int, default=256)
    parser.add_argument("--keep", type=int, default=24)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--region", default=str(ROOT / "runs" / "region_hard.json"))
    parser.add_argument("--policy", default="policies/pretrained/a1_flat.npz")
    parser.add_argument("--out", default=str(ROOT / "runs" / "test_set_hard.json"))
    parser.add_argument("--scores", help="also write each drawn level's choosing score here (CSV)")
    args = parser.parse_args()
    if not 1 <= args.keep <= args.draw:
        parser.error("--keep must be between 1 and --draw")
    region = json.loads(Path(args.region).read_text())
    levels = draw_levels(region, args.draw, args.seed)
    terrains = [{"name": f"drawn_{i:03d}", "encoding": e, "seed": CHOOSE_SEED + 10 * i} for i, e in enumerate(levels)]
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as handle:
        json.dump({"terrains": terrains}, handle)
    done = subprocess.run(["poet", "evaluate", "--policy", args.policy, "--encodings", handle.name, "--terrain-seeds", "2",
                           "--episodes", "1", "--seed", str(EPISODE_SEED), "--json"],
                          capture_output=True, text=True, cwd=ROOT, check=True)
    episodes = pd.DataFrame(json.loads(done.stdout)["episodes"])
    episodes["success"] = (~episodes["fell"].astype(bool)) & (episodes["distance_m"] >= SUCCESS_DISTANCE_M)
    episodes["level"] = episodes["terrain"].str.removeprefix("drawn_").astype(int)
    scores = episodes.groupby("level").agg(success=("success", "mean"), distance_m=("distance_m", "mean")).reset_index()
    if args.scores:
        scores.to_csv(args.scores, index=False, float_format="%.4f")
    chosen = scores.sort_values(["success", "distance_m", "level"], kind="stable").head(args.keep)["level"].tolist()
    document = {
        "version": 1,
        "description": (f"the {args.keep} hardest of {args.draw} levels drawn from region {region.get('name', '')} for "
                        f"the pre-trained policy, chosen on other terrain and episode seeds than a test uses"),
        "chosen_with": {"command": "python experiments/hard_target/choose_hard_set.py " + " ".join(sys.argv[1:]),
                        "policy": args.policy, "draw_seed": args.seed, "draw": args.draw,
                        "terrain_seeds": f"{CHOOSE_SEED} + 10 i + (0, 1) for drawn level i",
                        "episode_seeds": f"poet evaluate --seed {EPISODE_SEED}",
                        "success_on_choosing_episodes": round(float(scores.set_index("level").loc[chosen, "success"]
                                                                    .mean()), 4)},
        "terrains": [{"name": f"hard_{rank:02d}", "kind": "hard", "encoding": levels[i], "seed": TEST_SEED + 10 * i}
                     for rank, i in enumerate(sorted(chosen))],
    }
    Path(args.out).write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {args.out}: {args.keep} of {args.draw} levels, success {document['chosen_with']['success_on_choosing_episodes']}"
          f" on the choosing episodes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
