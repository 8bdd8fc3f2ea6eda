"""Where the student falls (issue 52's falls goal: at most 5% of hand-made and 8% of broad episodes).

    python experiments/student/falls_by_terrain.py results/hard_comparison/quick/random \
        > results/student/falls_by_terrain.csv

Over every final-tested run in the folders given (their final_test.csv), the fall share and mean distance per
hand-made terrain, and on the broad set per band of the hills' amplitude (encoding value 4: the OpenSimplex
bumps that the hard region is made of), with the episodes behind each row.
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import pandas as pd  # noqa: E402

from terrains import TEST_SETS  # noqa: E402

BANDS = [0.0, 0.25, 0.5, 0.75, 1.0]
tests = pd.concat([pd.read_csv(path) for folder in sys.argv[1:] for path in sorted(Path(folder).glob("*/final_test.csv"))])


def summary(frame, by, label):
    table = frame.groupby(by, observed=True).agg(falls=("fell", "mean"), distance_m=("distance_m", "mean"),
                                                 episodes=("fell", "size")).reset_index()
    return table.rename(columns={by: "group"}).assign(set=label)


handmade = summary(tests[tests["test_set"] == "handmade"], "terrain", "handmade").sort_values("falls")
broad = tests[tests["test_set"] == "broad"]
hills = {t["name"]: t["encoding"][4] for t in json.loads(Path(TEST_SETS["broad"]).read_text())["terrains"]}
band = pd.cut(broad["terrain"].map(hills), BANDS, include_lowest=True)
broad = summary(broad.assign(band=band.astype(str).map(lambda b: f"hills amplitude {b}")), "band", "broad")
table = pd.concat([handmade, broad])[["set", "group", "falls", "distance_m", "episodes"]]
table.round(3).to_csv(sys.stdout, index=False)
