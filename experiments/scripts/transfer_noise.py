"""How noisy is a transfer's comparison? The paired score difference of two agents on the episodes a transfer uses.

    python experiments/scripts/transfer_noise.py POLICY_A POLICY_B [--draws 10] [--episodes N] [--json FILE]

A transfer (poet/curricula/parts/transfers.py) scores every agent on an env's
``eval_episodes`` (2) fixed episodes, the same for every agent, and moves the
env to the challenger only if its mean objective beats the incumbent's by
``transfer_margin``. Here the two agents meet 8 grid cells (levels 3 and 6
of each type). Each draw is that env as a run with another seed would make
it (its own terrain seeds and episode seeds), and gives one 2-episode paired
difference. Per cell, the spread of the draws around their mean is the
noise a transfer's decision sees; the script prints it pooled over cells,
and the chance that a challenger no better than the incumbent clears each
margin (a normal approximation). One core, no Ray.
"""
import argparse
import json
import sys
from math import erf, sqrt
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import numpy as np  # noqa: E402

from poet.curricula import (
    PURPOSES,  # noqa: E402
    Agent,  # noqa: E402
    CurriculumConfig,  # noqa: E402
    Environment,  # noqa: E402
    load_grid,  # noqa: E402
    score_agents,  # noqa: E402
)
from poet.learner.workers import LocalPool  # noqa: E402
from policies import load_policy  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("policies", nargs=2)
parser.add_argument("--draws", type=int, default=10, help="envs made with run seeds 0 .. draws-1, per cell")
parser.add_argument("--episodes", type=int, default=0, help="episodes per comparison (default: eval_episodes, 2)")
parser.add_argument("--json", help="also write the numbers here")
args = parser.parse_args()

config = CurriculumConfig()
agents = []
for index, path in enumerate(args.policies):
    params, stats, _ = load_policy(path)
    agents.append(Agent(f"agent_{index}", params, stats, origin=path))
cells = [cell for cell in load_grid() if cell["level"] in (3, 6)]
settings = config.evaluation_settings()
episodes = args.episodes or config.eval_episodes
pool = LocalPool()
differences = np.zeros((len(cells), args.draws))  # (cells, draws): B minus A, mean over the paired episodes
for draw in range(args.draws):
    envs = [Environment.make(c, cell["encoding"], run_seed=draw, name=cell["name"]) for c, cell in enumerate(cells)]
    table = score_agents(pool, agents, envs, episodes=episodes, run_seed=draw, purpose=PURPOSES.index("transfer"),
                         settings=settings, shaping=config.shaping())
    differences[:, draw] = table.score[1] - table.score[0]
    print(f"draw {draw}: " + " ".join(f"{d:+.1f}" for d in differences[:, draw]), flush=True)
pool.close()

noise = float(np.sqrt(np.mean(np.var(differences, axis=1, ddof=1))))  # pooled within-cell std of a 2-episode diff
passing = {margin: 0.5 * (1 - erf(margin / (noise * sqrt(2)))) for margin in (0.0, 1.0, 2.0, 4.0, 6.0)}
report = {"policies": args.policies, "cells": [cell["name"] for cell in cells], "draws": args.draws,
          "episodes": episodes, "mean_difference_per_cell": differences.mean(axis=1).round(2).tolist(),
          "noise_std": round(noise, 2),
          "p_equal_challenger_clears_margin": {str(m): round(p, 3) for m, p in passing.items()}}
print(json.dumps(report, indent=1))
if args.json:
    Path(args.json).write_text(json.dumps(report, indent=1) + "\n")
