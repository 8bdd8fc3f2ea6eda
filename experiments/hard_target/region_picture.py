"""The picture of the hard region kept beside it in runs/: its bounds on the eight encoding parameters, and
six terrains of the hard test set (drawn from it) as top views.

usage: python experiments/hard_target/region_picture.py [--out runs/region_hard.png]
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from poet.curricula import load_region  # noqa: E402
from terrains import CELL_SIZE, COLS, ENCODING_NAMES, ROWS, heightfield, named_test_set  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/region_hard.png")
    args = parser.parse_args()
    region, terrains = load_region("hard"), named_test_set("hard")[:6]
    figure = plt.figure(figsize=(13, 5.2))
    bounds = figure.add_axes([0.13, 0.12, 0.23, 0.76])
    rows = np.arange(len(ENCODING_NAMES))[::-1]
    bounds.barh(rows, np.ones(len(rows)), color="0.9", label="the whole box")
    bounds.barh(rows, np.asarray(region.high) - np.asarray(region.low), left=region.low, color="tab:red",
                alpha=0.7, label="region hard")
    for terrain in named_test_set("hard"):
        bounds.scatter(terrain["encoding"], rows, s=6, color="k", alpha=0.35)
    bounds.set_yticks(rows, ENCODING_NAMES, fontsize=8)
    bounds.set_xlim(0, 1)
    bounds.set_xlabel("encoding value (dots: the 24 levels of the hard test set)", fontsize=8)
    bounds.set_title("runs/region_hard.json: where the pre-trained\npolicy succeeds in about a tenth of episodes",
                     fontsize=9)
    bounds.legend(fontsize=7, loc="lower right")
    extent = (-COLS * CELL_SIZE / 2, COLS * CELL_SIZE / 2, -ROWS * CELL_SIZE / 2, ROWS * CELL_SIZE / 2)
    for k, terrain in enumerate(terrains):
        axis = figure.add_axes([0.42 + 0.195 * (k % 3), 0.53 - 0.45 * (k // 3), 0.16, 0.36])
        image = axis.imshow(heightfield(terrain["encoding"], terrain["seed"]), origin="lower", extent=extent,
                            cmap="terrain")
        axis.set_title(f"{terrain['name']} (terrain seed {terrain['seed']})", fontsize=8)
        axis.tick_params(labelsize=6)
        figure.colorbar(image, ax=axis, fraction=0.046, pad=0.02).ax.tick_params(labelsize=6)
    figure.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
