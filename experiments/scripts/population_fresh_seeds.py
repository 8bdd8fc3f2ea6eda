"""A population's answer on fresh terrain seeds: per terrain, the agent chosen on the run's last test, scored anew.

    python experiments/scripts/population_fresh_seeds.py RUN TERRAINS.json --out REPORT.json [--terrain-seeds 4] [--episodes 2]

Picking each terrain's best agent on the last test and reporting that same
test would report luck (the best of many noisy means). Here the choice is
made on the last test's episodes and the score comes from height maps the
run never saw (for example results/flagship_long/test_set_fresh_seeds.json).
The report has the layout of ``poet evaluate --json`` (``summary`` with
``per_terrain``, and the episodes), plus ``chosen``: the agent per terrain,
so ``experiments/scripts/evaluation_table.py`` tables it beside single policies.
Episodes run one after another in this process (one core), with the seeds
``poet evaluate`` uses.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

from poet.analysis.runs import read_run
from poet.commands.evaluate import evaluate_policy_file

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("run", help="a run directory with test.csv and agents/")
parser.add_argument("terrains", help="a JSON file of terrains (name, encoding, seed)")
parser.add_argument("--out", required=True, help="the JSON report to write")
parser.add_argument("--terrain-seeds", type=int, default=4)
parser.add_argument("--episodes", type=int, default=2)
args = parser.parse_args()

run = Path(args.run)
test = read_run(run)["test"]
last = test[test["iteration"] == test["iteration"].max()]
chosen = last.groupby(["terrain", "agent"])["distance_m"].mean().unstack().idxmax(axis=1).to_dict()
terrains = json.loads(Path(args.terrains).read_text())["terrains"]
missing = [t["name"] for t in terrains if t["name"] not in chosen]
if missing:
    sys.exit(f"error: the run's last test has no rows for {', '.join(missing)}")

episodes, per_terrain = [], {}
for terrain in terrains:
    agent = chosen[terrain["name"]]
    report = evaluate_policy_file(run / "agents" / f"{agent}.npz", [terrain], episodes=args.episodes,
                                  terrain_seeds=args.terrain_seeds)
    episodes += [dict(row, agent=agent) for row in report["episodes"]]
    per_terrain[terrain["name"]] = {key: report["summary"][key] for key in ("mean_distance_m", "falls", "mean_reward")}
    print(f"{terrain['name']}: {agent} {report['summary']['mean_distance_m']:.2f} m, "
          f"{report['summary']['falls']} falls", file=sys.stderr)

summary = {"mean_distance_m": round(float(np.mean([r["distance_m"] for r in episodes])), 4),
           "falls": int(sum(r["fell"] for r in episodes)), "episodes": len(episodes),
           "mean_reward": round(float(np.mean([r["reward"] for r in episodes])), 4), "per_terrain": per_terrain}
report = {"run": str(run), "iteration": int(last["iteration"].iloc[0]), "chosen": chosen, "episodes": episodes,
          "summary": summary}
Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
print(f"wrote {args.out}: {summary['mean_distance_m']:.3f} m, {summary['falls']}/{summary['episodes']} falls",
      file=sys.stderr)
