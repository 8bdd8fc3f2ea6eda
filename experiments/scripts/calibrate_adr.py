"""ADR's thresholds, calibrated: the success rate of the pre-trained policy's ARS rollouts (training settings,
the `medium` budget's ARS) on flat ground and on one terrain type at a time, by height.

    python experiments/scripts/calibrate_adr.py results/teachers/adr_calibration.csv

One scoring step (no update) of 32 directions, +-, per terrain, on 4 terrain seeds: 64 episodes each.
"""

import csv
import sys

import numpy as np

from poet.curricula import Agent, Archive, Budget, Lesson, School, Trainee, budget_config, level_numbers
from poet.learner.workers import LocalPool
from policies import PRETRAINED_FLAT, load_policy

HEIGHTS = (0.0, 0.25, 0.5, 0.75, 1.0)
TYPES = {"mountains": 0, "steps": 2, "hills": 4, "stairs": 6}


def main(out: str) -> None:
    params, stats, _ = load_policy(PRETRAINED_FLAT)
    config = budget_config("medium")
    school = School(config=config, seed=0, pool=LocalPool(), budget=Budget(10**12), archive=Archive(),
                    init_agent=Agent("init", params, stats))
    agent = school.init_agent("init")
    rows = []
    for kind, entry in TYPES.items():
        for height in HEIGHTS if kind == "mountains" else HEIGHTS[1:]:
            encoding = [0.0] * 8
            encoding[entry] = height
            encoding[entry + 1] = 0.5
            env = school.make_env(encoding)
            school.archive.add(env)
            (result,) = school.train(Lesson([[Trainee(agent, [env], learn=False)]]))[0]
            numbers = level_numbers([result])[env.id]
            falls = float(np.mean([r.fell for r in result.rollouts]))
            distance = float(np.mean([r.distance for r in result.rollouts]))
            name = "flat" if height == 0 else kind
            rows.append({"terrain": name, "height": height, "episodes": len(result.rollouts),
                         "success": round(numbers["success"], 4), "falls": round(falls, 4),
                         "distance_m": round(distance, 3)})
            print(rows[-1], flush=True)
    with open(out, "w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


if __name__ == "__main__":
    main(sys.argv[1])
