"""Populations on the plain stairs, with the agent chosen on the test and scored on new episodes.

    python experiments/scripts/stairs_held_out.py RUN [RUN ...] [--episodes 8] [--json FILE]

A run's test reuses its episode seeds on every terrain seed, and the plain
stairs are one height map whatever the seed, so with one test episode per
seed (the `quick` budget) a population's "held-out" answer there is its
best agent's own episode (docs/curricula.md, "The test set's plain stairs
are copies on their second seed"). This scores that same choice on
``--episodes`` new episodes (episode seeds 1000 onwards, the terrain's own
map), for the first and the last test. Prints one row per (run, terrain).
"""
import argparse
import json
import sys
from pathlib import Path

from poet.analysis.runs import read_run
from poet.commands.evaluate import evaluate_policy_file
from poet.curricula import answers
from terrains import default_test_set

PLAIN_STAIRS = ("stairs", "steep_stairs", "tall_stairs")

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("runs", nargs="+", help="run directories of populations")
parser.add_argument("--episodes", type=int, default=8)
parser.add_argument("--json", help="also write the rows here")
args = parser.parse_args()

terrains = {t["name"]: t for t in default_test_set()}
out = []
for run_dir in map(Path, args.runs):
    run = read_run(run_dir)
    test = run["test"]
    last = test[test["iteration"] == test["iteration"].max()]
    first = test[test["iteration"] == test["iteration"].min()]
    reported = answers(last).set_index("terrain")["distance_m"]
    start = answers(first).set_index("terrain")["distance_m"]
    for name in PLAIN_STAIRS:
        chosen = last[last["terrain"] == name].groupby("agent")["distance_m"].mean().idxmax()
        report = evaluate_policy_file(run_dir / "agents" / f"{chosen}.npz", [terrains[name]],
                                      episodes=args.episodes, seed=1000)
        row = {"run": str(run_dir), "terrain": name, "agent": chosen, "start_m": round(float(start[name]), 4),
               "reported_m": round(float(reported[name]), 4),
               "new_episodes_m": report["summary"]["mean_distance_m"], "new_episodes_falls": report["summary"]["falls"]}
        out.append(row)
        print(json.dumps(row), flush=True)
if args.json:
    Path(args.json).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.json}", file=sys.stderr)
