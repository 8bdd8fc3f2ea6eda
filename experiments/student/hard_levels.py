"""Which levels of the hard set any agent of the hard comparison has solved: per hard terrain, each arm's
success (upright and at least 1 m) over its final-test episodes, and the best run's, from the committed runs.

    python experiments/student/hard_levels.py results/hard_comparison/quick results/hard_comparison/medium \
        > results/student/hard_levels.csv

A level no agent has solved is not shown to be beyond a blind policy (that needs a specialist trained on it
alone); it is where to look. Every agent here is a single generalist, so its episodes are its answers.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import pandas as pd  # noqa: E402

from poet.analysis.runs import read_labelled_runs  # noqa: E402

rows = []
for folder in sys.argv[1:]:
    budget = Path(folder).name
    for run in read_labelled_runs([folder], test_file="final_test.csv"):
        hard = run["test"][run["test"]["test_set"] == "hard"]
        for terrain, episodes in hard.groupby("terrain", sort=False):
            rows.append({"terrain": terrain, "arm": f"{run['label']} ({budget})", "seed": run["seed"],
                         "success": episodes["success"].mean(), "distance_m": episodes["distance_m"].mean(),
                         "fell": episodes["fell"].mean(), "episodes": len(episodes)})
table = pd.DataFrame(rows)
per_arm = table.groupby(["terrain", "arm"], sort=False)["success"].mean().unstack("arm")
summary = pd.DataFrame({
    "best_run_success": table.groupby("terrain", sort=False)["success"].max(),
    "runs_with_a_success": table.groupby("terrain", sort=False)["success"].apply(lambda s: int((s > 0).sum())),
    "runs": table.groupby("terrain", sort=False)["success"].size(),
    "mean_distance_m": table.groupby("terrain", sort=False)["distance_m"].mean(),
    "mean_fell": table.groupby("terrain", sort=False)["fell"].mean(),
}).join(per_arm)
summary.sort_values("best_run_success").round(3).to_csv(sys.stdout, index_label="terrain")
