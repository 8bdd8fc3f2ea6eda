"""Issue 20: the `medium` budget, from the two `long` runs (the flagship open generalist and domain randomisation).

For each N on a 0.5 M grid: each run's hand-made test-set distance (mean over terrains, the run's answer at each
test) averaged over its tests in (N - 1 M, N], and the open generalist's lead.  The medium budget is the smallest
N at which that lead exceeds 0.5 m, the most that one test's mean moves from the next (docs/curricula.md), so
the lead is larger than the noise of a single test.  One seed each: this chooses a budget, it proves nothing.
    python experiments/scripts/medium_budget.py OPEN_GENERALIST_RUN RANDOM_RUN [CSV]
"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

LEAD_M, WINDOW = 0.5, 1_000_000


def curve(path):
    from poet.analysis.curves import test_curve
    from poet.analysis.runs import read_run

    table = test_curve(read_run(path), within_budget=False)
    return table["env_steps"].to_numpy(), table["value"].to_numpy()


if __name__ == "__main__":
    import pandas as pd

    (xa, ya), (xb, yb) = curve(sys.argv[1]), curve(sys.argv[2])
    rows = []
    for n in np.arange(WINDOW, min(xa.max(), xb.max()) + 1, WINDOW / 2):
        a = ya[(xa > n - WINDOW) & (xa <= n)].mean()
        b = yb[(xb > n - WINDOW) & (xb <= n)].mean()
        rows.append({"env_steps": int(n), "open_generalist_m": round(a, 3), "random_m": round(b, 3),
                     "lead_m": round(a - b, 3)})
    table = pd.DataFrame(rows)
    print(table.to_string(index=False))
    if len(sys.argv) > 3:
        table.to_csv(sys.argv[3], index=False)
    clear = table[table["lead_m"] > LEAD_M]
    print("medium budget:", int(clear["env_steps"].iloc[0]) if len(clear) else "none (the lead never exceeds "
          f"{LEAD_M} m)")
