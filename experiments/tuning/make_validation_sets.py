"""Issue 52: the validation terrains `poet tune` scores its trials on, disjoint from every test set in their
levels and their terrain seeds, so that tuning flatters no test.

- runs/validation_set_hard.json: 12 levels drawn uniformly from the hard region (runs/region_hard.json), the
  region the hard test set was drawn from, with draw seed 52 (the hard set's levels came from draw seed 0);
  terrain seeds 70000 + 10 i.
- runs/validation_set_broad.json: 24 terrains from the broad test distribution
  (terrains.test_set.draw_broad_test_set) with seed 5252 (the broad test set's is 2026); terrain seeds 80000 + i.

    python experiments/tuning/make_validation_sets.py
"""

import json
from pathlib import Path

import numpy as np

from poet.curricula import load_region
from terrains import draw_broad_test_set

ROOT = Path(__file__).resolve().parents[2]


def write(name: str, description: str, terrains: list[dict]) -> None:
    document = {"version": 1, "description": description, "terrains": terrains}
    (ROOT / "runs" / name).write_text(json.dumps(document, indent=1) + "\n")


def main() -> None:
    rng = np.random.default_rng(52)
    region = load_region("hard")
    hard = [{"name": f"validation_hard_{i:02d}", "kind": "hard",
             "encoding": [round(float(v), 3) for v in region.draw(rng)], "seed": 70000 + 10 * i} for i in range(12)]
    write("validation_set_hard.json", "validation levels for poet tune: 12 drawn uniformly from region hard with "
          "draw seed 52 (experiments/tuning/make_validation_sets.py); never a test level", hard)
    broad = draw_broad_test_set(24, seed=5252, first_terrain_seed=80000)
    for terrain in broad:
        terrain["name"] = terrain["name"].replace("broad_", "validation_broad_")
    write("validation_set_broad.json", "validation terrains for poet tune: 24 drawn from the broad test "
          "distribution with seed 5252 (experiments/tuning/make_validation_sets.py); never a test terrain", broad)


if __name__ == "__main__":
    main()
