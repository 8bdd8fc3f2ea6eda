"""What the hard levels' ground is like where a test episode walks, beside how often the runs solved them
(issue 52: which levels are within a blind policy's reach, and why).

    python experiments/student/hard_level_terrain.py results/student/hard_levels.csv \
        results/hard_comparison/quick/random/seed_0/final_test.csv [FIGURE.png] > results/student/hard_level_terrain.csv

Per hard level, over the terrain seeds its final tests use (read off the given final_test.csv's hard rows), the
height field in the corridor a success needs: 1.5 m ahead of the start, 0.2 m either side (the robot starts
at the field's centre facing +x, along its columns). Its height range (m), the root-mean-square and the 95th
percentile of the ground's slope (rise over run, from the cell-to-cell gradient), and the largest rise along
the path within 0.1 m (a step or a bump's flank the feet must clear). Joined to ``hard_levels.csv``: how many
of the 45 runs of the hard comparison succeeded there at least once, and the mean success over their arms.
Spearman's rank correlation of each measure with the mean success goes to stderr. No simulation: the same
generator the env uses (terrains.generate.heightfield). With FIGURE.png, the mean success against the slope's
root-mean-square, a point per level, the never-solved ones marked.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from terrains import CELL_SIZE, COLS, ROWS, heightfield, named_test_set  # noqa: E402

AHEAD_M, SIDE_M, WINDOW_M = 1.5, 0.2, 0.1


def corridor_measures(heights: np.ndarray) -> dict:
    centre_row, centre_col = (ROWS - 1) // 2, (COLS - 1) // 2
    side, ahead = int(round(SIDE_M / CELL_SIZE)), int(round(AHEAD_M / CELL_SIZE))
    patch = heights[centre_row - side:centre_row + side + 1, centre_col:centre_col + ahead + 1]
    d_row, d_col = np.gradient(patch, CELL_SIZE)
    slope = np.hypot(d_row, d_col)
    window = int(round(WINDOW_M / CELL_SIZE))
    rises = [np.max(patch[:, k:k + window + 1], axis=1) - patch[:, k] for k in range(patch.shape[1] - window)]
    return {"height_range_m": float(patch.max() - patch.min()), "slope_rms": float(np.sqrt(np.mean(slope ** 2))),
            "slope_p95": float(np.percentile(slope, 95)), "largest_rise_m": float(np.max(rises))}


levels_file, final_test, *figure = sys.argv[1:]
levels = pd.read_csv(levels_file, index_col="terrain")
arms = [column for column in levels.columns if column.endswith(")")]  # the arms' mean success columns
hard_rows = pd.read_csv(final_test).query("test_set == 'hard'")
rows = []
for terrain in named_test_set("hard"):
    seeds = sorted(hard_rows.loc[hard_rows["terrain"] == terrain["name"], "terrain_seed"].unique())
    measures = pd.DataFrame([corridor_measures(heightfield(terrain["encoding"], int(seed))) for seed in seeds])
    row = {"terrain": terrain["name"], "terrain_seeds": len(seeds)}
    row.update({name: round(value, 3) for name, value in measures.mean().items()})
    row["runs_with_a_success"] = int(levels.loc[terrain["name"], "runs_with_a_success"])
    row["mean_success"] = round(float(levels.loc[terrain["name"], arms].mean()), 3)
    rows.append(row)
table = pd.DataFrame(rows).sort_values("mean_success")
table.to_csv(sys.stdout, index=False)
for measure in ("height_range_m", "slope_rms", "slope_p95", "largest_rise_m"):
    rho = table[measure].rank().corr(table["mean_success"].rank())
    print(f"{measure}: Spearman rho with the mean success {rho:+.2f}", file=sys.stderr)
if figure:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    solved = table["runs_with_a_success"] > 0
    ax.scatter(table.loc[solved, "slope_rms"], table.loc[solved, "mean_success"], label="solved by some run")
    ax.scatter(table.loc[~solved, "slope_rms"], table.loc[~solved, "mean_success"], marker="x", color="C3",
               label="solved by none of the 45 runs")
    for _, row in table.iterrows():
        ax.annotate(row["terrain"].removeprefix("hard_"), (row["slope_rms"], row["mean_success"]), fontsize=7,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("slope of the ground on the path, root-mean-square (rise over run)")
    ax.set_ylabel("success, mean over the hard comparison's arms")
    ax.set_title("the hard set's levels: rougher ground, fewer successes")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(figure[0], dpi=120)
