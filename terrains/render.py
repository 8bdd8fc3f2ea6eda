"""Pictures of heightfields: a top view with a colour bar and a 3-D view per terrain."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from terrains.generate import CELL_SIZE, COLS, ROWS


def render_heightmaps(terrains: list[tuple[str, np.ndarray]], out_path) -> Path:
    """Draw each (title, heightfield (256, 256)) as a top view and a 3-D surface into one PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    count = len(terrains)
    figure = plt.figure(figsize=(8, 3.6 * count))
    extent = (-COLS * CELL_SIZE / 2, COLS * CELL_SIZE / 2, -ROWS * CELL_SIZE / 2, ROWS * CELL_SIZE / 2)
    xs = (np.arange(COLS) - (COLS - 1) / 2) * CELL_SIZE
    ys = (np.arange(ROWS) - (ROWS - 1) / 2) * CELL_SIZE
    grid_x, grid_y = np.meshgrid(xs, ys)
    for index, (title, field) in enumerate(terrains):
        top = figure.add_subplot(count, 2, 2 * index + 1)
        image = top.imshow(field, origin="lower", extent=extent, cmap="terrain")
        top.set_title(title, fontsize=9)
        top.set_xlabel("x (m)")
        top.set_ylabel("y (m)")
        figure.colorbar(image, ax=top, label="height (m)")
        surface = figure.add_subplot(count, 2, 2 * index + 2, projection="3d")
        stride = 4
        surface.plot_surface(
            grid_x[::stride, ::stride], grid_y[::stride, ::stride], field[::stride, ::stride],
            cmap="terrain", linewidth=0, antialiased=False,
        )
        surface.set_xlabel("x (m)")
        surface.set_ylabel("y (m)")
        surface.set_zlabel("z (m)")
        surface.set_box_aspect((1, 1, 0.3))
    figure.tight_layout()
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out_path, dpi=80)
    plt.close(figure)
    return out_path
