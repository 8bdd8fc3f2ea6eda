"""Plots of run outputs: pre-training curves, comparison curves and figures, archive pictures.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from poet.analysis.metrics import COMPARE_METRICS, METRICS, X_AXES
from poet.analysis.runs import AnalysisError
from terrains import CELL_SIZE, COLS, ENCODING_NAMES, ROWS, heightfield

METRICS_NEEDED = {"iteration", "wall_time_s", "env_steps", "eval_distance_m", "eval_reward", "mean_rollout_reward"}


def read_metrics(spec: str):
    """A ``metrics.csv`` as a DataFrame; ``PATH:N`` keeps only its first N iterations."""
    import pandas as pd

    path, keep = spec, None
    head, _, tail = spec.rpartition(":")
    if head and tail.isdigit():
        path, keep = head, int(tail)
    try:
        frame = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise AnalysisError(f"cannot read metrics file {path}: {error}") from None
    if not METRICS_NEEDED <= set(frame.columns) or frame.empty:
        raise AnalysisError(f"metrics file {path} lacks rows or columns {sorted(METRICS_NEEDED - set(frame.columns))}")
    if keep is not None:
        if keep < 1 or keep > len(frame):
            raise AnalysisError(f"metrics file {path} has {len(frame)} iterations, cannot keep {keep}")
        frame = frame.iloc[:keep]
    return frame


def chain_metrics(specs):
    """Phases of one training, each started from the policy the one before it stopped at.

    ``specs``: ``PATH:N`` for every phase but the last (N = the iteration
    count of the policy the next phase started from) and ``PATH``.  Wall
    time, env steps and iteration continue across phases; a ``phase``
    column (1, 2, ...) says which phase a row belongs to.
    """
    import pandas as pd

    frames, offsets = [], {"iteration": 0, "wall_time_s": 0.0, "env_steps": 0}
    for phase, spec in enumerate(specs, start=1):
        frame = read_metrics(spec).copy()
        for column, offset in offsets.items():
            frame[column] = frame[column] + offset
        frame.insert(0, "phase", phase)
        offsets = {"iteration": int(frame["iteration"].iloc[-1]) + 1, "wall_time_s": float(frame["wall_time_s"].iloc[-1]),
                   "env_steps": int(frame["env_steps"].iloc[-1])}
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def plot_pretrain_curve(metrics_csv, out_png, *, window: int = 10) -> Path:
    """Evaluation distance and reward against wall time and env steps, from one ``metrics.csv`` or a chain.

    ``metrics_csv``: a path, or a list of phase specs for ``chain_metrics``.
    """
    specs = [str(metrics_csv)] if isinstance(metrics_csv, (str, Path)) else [str(s) for s in metrics_csv]
    return plot_metrics_frame(chain_metrics(specs), out_png, window=window)


def plot_metrics_frame(frame, out_png, *, window: int = 10) -> Path:
    """The learning-curve figure of a ``chain_metrics`` frame.

    Thin lines are per iteration; thick lines are a centred rolling mean over
    ``window`` iterations; dotted lines mark where a phase starts.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(2, 2, figsize=(10, 6.5))
    for column, (x_name, x_label, scale) in enumerate(
        (("wall_time_s", "wall time (min)", 1 / 60), ("env_steps", "env steps (millions)", 1e-6))
    ):
        x = frame[x_name] * scale
        for row, (y_name, y_label) in enumerate((("eval_distance_m", "evaluation distance in 7 s (m)"),
                                                  ("eval_reward", "reward per episode"))):
            axis = axes[row, column]
            axis.plot(x, frame[y_name], color="tab:blue", alpha=0.3, linewidth=0.8)
            axis.plot(x, frame[y_name].rolling(window, center=True, min_periods=1).mean(), color="tab:blue",
                      linewidth=2, label="evaluation (no pushes)")
            if y_name == "eval_reward":
                axis.plot(x, frame["mean_rollout_reward"].rolling(window, center=True, min_periods=1).mean(),
                          color="tab:orange", linewidth=1.5, label="training rollouts (pushes, perturbed)")
                axis.legend(fontsize=8)
            for start in frame.index[frame["phase"].diff() > 0]:
                axis.axvline(x[start], color="grey", linestyle=":", linewidth=1)
            axis.set_xlabel(x_label)
            axis.set_ylabel(y_label)
            axis.grid(alpha=0.3)
    phases = f" in {frame['phase'].iloc[-1]} phases" if frame["phase"].iloc[-1] > 1 else ""
    figure.suptitle(f"pre-training: {len(frame)} ARS iterations{phases}")
    figure.tight_layout()
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out_png, dpi=90)
    plt.close(figure)
    return out_png


# A comparison figure's panel (inches at the figures' 90 dpi): three test sets side by side stay under 1,200
# pixels, so a page shows them at their own size, their 10-point text legible.
PANEL_WIDTH = 4.4


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(figure, out_png) -> Path:
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out_png, dpi=90)
    _pyplot().close(figure)
    return out_png


def _in_progress_note(summaries, algorithm: str) -> str:
    own = [s for s in summaries if s["algorithm"] == algorithm]
    running = sum(not s["finished"] for s in own)
    return f"{algorithm} ({len(own)} seed{'s' if len(own) != 1 else ''}" + (
        f", {running} in progress)" if running else ")")


def _all_seeds_and_tail(rows):
    """(rows where every seed of the algorithm counts, the rest from the last such row on).

    Seeds end at different env steps; beyond the first seed's end the IQM is
    over fewer seeds and jumps, so it is drawn apart (dotted, no band).
    """
    full = rows["n"].to_numpy() == rows["n"].max()
    last = int(full.nonzero()[0].max())
    return rows.iloc[: last + 1], rows.iloc[last:]


def _draw_iqm_and_band(axis, rows, *, x: str, colour=None, label=None, alpha=0.2):
    """The IQM and its 95% interval where all seeds count, and the fewer-seed tail dotted. True if it drew a tail."""
    full, tail = _all_seeds_and_tail(rows)
    line, = axis.plot(full[x], full["iqm"], color=colour, label=label)
    axis.fill_between(full[x], full["low"], full["high"], alpha=alpha, color=line.get_color(), linewidth=0)
    if len(tail) > 1:
        axis.plot(tail[x], tail["iqm"], color=line.get_color(), linestyle=":", linewidth=1.0)
    return len(tail) > 1


def _notes(tails, summaries) -> list[str]:
    """What the title must say about how the curves were drawn."""
    return (["dotted: beyond a seed's end, fewer seeds"] if any(tails) else []) + (
        ["runs in progress drawn as far as they got"] if any(not s["finished"] for s in summaries) else [])


def _log_x(axes, table, x: str) -> None:
    """Symmetric-log x axis, linear up to a tenth of the shortest curve's end, so x = 0 (the start) stays in view.

    For a long run beside short ones: on a linear axis the short runs fill a sliver at the left.
    """
    shortest = float(table.groupby("algorithm")[x].max().min())
    if shortest > 0:
        for axis in axes:
            axis.set_xscale("symlog", linthresh=shortest / 10)


def plot_compare(table, summaries, out_png, *, x: str, metric: str, log_x: bool = False,
                 excluded=(), test_set: str = "handmade", past_budget: bool = False) -> Path:
    """Each algorithm's test curve: the IQM over seeds and terrains, shaded its 95% stratified bootstrap interval.

    ``excluded``: the test terrains left out of the mean, named in the title.
    """
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(7.5, 4.5))
    tails = [_draw_iqm_and_band(axis, rows, x=x, label=_in_progress_note(summaries, algorithm))
             for algorithm, rows in table.groupby("algorithm", sort=False)]
    if log_x:
        _log_x([axis], table, x)
    axis.set_xlabel(X_AXES[x] + (" (symmetric log scale)" if log_x else ""))
    axis.set_ylabel(METRICS[metric])
    title = f"{test_set} test set: IQM over seeds x terrains, 95% stratified bootstrap interval"
    if excluded:
        title += f",\nwithout {', '.join(excluded)}"
    notes = _notes(tails, summaries) + (["tests past the budget included"] if past_budget else [])
    if notes:
        title += "\n(" + "; ".join(notes) + ")"
    axis.set_title(title, fontsize=10)
    axis.grid(alpha=0.3)
    axis.legend(fontsize=10)
    figure.tight_layout()
    return _save(figure, out_png)


def plot_compare_per_terrain(table, summaries, out_png, *, x: str, metric: str, log_x: bool = False,
                             test_set: str = "handmade", past_budget: bool = False) -> Path:
    """One panel per test terrain, each algorithm's IQM curve over seeds (and its 95% interval) in it."""
    plt = _pyplot()
    terrains = list(dict.fromkeys(table["terrain"]))
    cols = 4
    rows_count = (len(terrains) + cols - 1) // cols
    figure, axes = plt.subplots(rows_count, cols, figsize=(3.3 * cols, 2.6 * rows_count), squeeze=False,
                                sharex=True, sharey=True)
    colours = {a: f"C{i}" for i, a in enumerate(dict.fromkeys(table["algorithm"]))}
    tails = []
    for axis, terrain in zip(axes.ravel(), terrains):
        for algorithm, rows in table[table["terrain"] == terrain].groupby("algorithm", sort=False):
            tails.append(_draw_iqm_and_band(axis, rows, x=x, colour=colours[algorithm],
                                             label=_in_progress_note(summaries, algorithm), alpha=0.15))
        axis.set_title(terrain, fontsize=9)
        axis.grid(alpha=0.3)
    for axis in axes.ravel()[len(terrains):]:
        axis.axis("off")
    if log_x:
        _log_x(axes.ravel(), table, x)
    for axis in axes[-1]:
        axis.set_xlabel(X_AXES[x] + (" (symlog)" if log_x else ""), fontsize=8)
    for axis in axes[:, 0]:
        axis.set_ylabel(METRICS[metric], fontsize=8)
    axes.ravel()[0].legend(fontsize=7)
    notes = _notes(tails, summaries)
    note = f" ({'; '.join(notes)})" if notes else ""
    past = "\n(tests past the budget included)" if past_budget else ""
    figure.suptitle(f"per {test_set} test terrain: IQM over seeds, 95% stratified bootstrap interval{note}{past}",
                    fontsize=10)
    figure.tight_layout()
    return _save(figure, out_png)


def plot_comparison(figures, out_png, *, metric: str) -> list[Path]:
    """``poet compare``'s figures with rliable's plots: the IQM and the probability of improvement per test set
    (``out_png``), and the performance profiles (``*_profile.png``).

    ``figures``: (test set, the table of ``poet.analysis.comparisons.compare``, its performance profiles, taus) per test set.
    """
    from matplotlib.lines import Line2D
    from rliable import plot_utils

    plt = _pyplot()
    label = COMPARE_METRICS[metric][2]
    out_png = Path(out_png)
    count = len(figures)
    rows = len(figures[0][1])
    figure, axes = plt.subplots(2, count, figsize=(PANEL_WIDTH * count, 3.2 + 0.9 * rows), squeeze=False,
                                gridspec_kw={"height_ratios": [1, 1.3]})
    for column, (test_set, table, _, _) in enumerate(figures):
        algorithms = list(table["algorithm"])
        colours = {a: f"C{i}" for i, a in enumerate(algorithms)}
        axis = axes[0, column]
        for i, row in enumerate(table.itertuples()):
            axis.barh(i, row.iqm_high - row.iqm_low, left=row.iqm_low, height=0.6, color=colours[row.algorithm],
                      alpha=0.75)
            axis.vlines(row.iqm, i - 0.3, i + 0.3, color="k", linewidth=1.2)
        # bars stick to the axis edge by default, which hides a zero-width interval (one run) at either end
        axis.use_sticky_edges = False
        axis.margins(x=0.08)
        axis.set_yticks(range(len(algorithms)), algorithms, fontsize=10)
        axis.set_xlabel(f"IQM of {label}", fontsize=10)
        axis.set_title(f"{test_set} test set at {int(table['at_steps'].iloc[0]):,} steps", fontsize=11)
        others = table.dropna(subset=["improvement"]) if "improvement" in table else table.iloc[:0]
        axis = axes[1, column]
        if len(others):
            reference = table["reference"].iloc[0]
            plot_utils.plot_probability_of_improvement(
                {f"{a},{reference}": p for a, p in zip(others["algorithm"], others["improvement"])},
                {f"{a},{reference}": np.array([lo, hi]) for a, lo, hi in
                 zip(others["algorithm"], others["improvement_low"], others["improvement_high"])},
                ax=axis, colors=[colours[a] for a in others["algorithm"]],
                xticks=[0, 0.25, 0.5, 0.75, 1], xlabel="P(X better than Y)", labelsize=10, ticklabelsize=10)
            # a probability's whole scale, the same in every panel, with room for a zero-width interval at 0
            # or 1 (one run); 0.5 is "neither better"
            axis.set_xlim(-0.04, 1.04)
            axis.axvline(0.5, color="0.5", linestyle="--", linewidth=0.8)
        else:
            axis.axis("off")
    figure.tight_layout()
    paths = [_save(figure, out_png)]
    figure, axes = plt.subplots(1, count, figsize=(PANEL_WIDTH * count, 3.8), squeeze=False)
    for axis, (test_set, table, profiles, taus) in zip(axes[0], figures):
        algorithms = list(table["algorithm"])
        plot_utils.plot_performance_profiles(
            {a: profiles[a][0] for a in algorithms}, taus,
            performance_profile_cis={a: np.array([profiles[a][1], profiles[a][2]]) for a in algorithms},
            ax=axis, colors={a: f"C{i}" for i, a in enumerate(algorithms)}, xlabel=f"{label} (tau)",
            ylabel="share of run x terrain scores > tau", labelsize=10, ticklabelsize=10)
        axis.set_title(f"{test_set} test set", fontsize=11)
        handles = [Line2D([], [], color=f"C{i}") for i in range(len(algorithms))]  # not the bands' patches
        axis.legend(handles, algorithms, fontsize=9)
    figure.tight_layout()
    paths.append(_save(figure, out_png.with_name(out_png.stem + "_profile.png")))
    return paths


def plot_archive_gallery(rows, out_png, *, run_seed: int = 0) -> Path:
    """Top views of archive envs (``rows``: dicts with env_id, name, the encoding columns), in a grid."""
    plt = _pyplot()
    cols = min(4, len(rows))
    count = (len(rows) + cols - 1) // cols
    figure, axes = plt.subplots(count, cols, figsize=(3.2 * cols, 3.4 * count), squeeze=False)
    extent = (-COLS * CELL_SIZE / 2, COLS * CELL_SIZE / 2, -ROWS * CELL_SIZE / 2, ROWS * CELL_SIZE / 2)
    for axis, row in zip(axes.ravel(), rows):
        encoding = [float(row[name]) for name in ENCODING_NAMES]
        field = heightfield(encoding, seed=int(row.get("terrain_seed", run_seed)))
        image = axis.imshow(field, origin="lower", extent=extent, cmap="terrain")
        figure.colorbar(image, ax=axis, fraction=0.046, pad=0.02)
        axis.set_title(f"env {int(row['env_id'])} {row['name']}\n" + " ".join(f"{v:.2f}" for v in encoding), fontsize=7)
        axis.set_xticks([])
        axis.set_yticks([])
    for axis in axes.ravel()[len(rows):]:
        axis.axis("off")
    figure.tight_layout()
    return _save(figure, out_png)


def plot_archive_spread(archive, out_png) -> Path:
    """How the archive spread over the encoding space (``archive_spread_figure``), as a PNG."""
    return _save(archive_spread_figure(archive), out_png)


def archive_spread_figure(archive):
    """How the archive spread over the encoding space: each parameter against the iteration an env was
    created, and a 2-D projection (principal components) of the encodings, coloured by creation time."""
    plt = _pyplot()
    figure, axes = plt.subplots(3, 3, figsize=(11, 9))
    created = archive["created"].to_numpy(dtype=float)
    encodings = archive[list(ENCODING_NAMES)].to_numpy(dtype=float)
    for index, (axis, name) in enumerate(zip(axes.ravel(), ENCODING_NAMES)):
        axis.scatter(created, encodings[:, index], c=created, cmap="viridis", s=14)
        axis.set_title(name, fontsize=9)
        axis.set_ylim(-0.05, 1.05)
        axis.set_xlabel("created at iteration", fontsize=8)
        axis.grid(alpha=0.3)
    axis = axes.ravel()[-1]
    centred = encodings - encodings.mean(axis=0) if len(encodings) else encodings
    if len(encodings) > 1 and np.abs(centred).max() > 0:
        _, _, components = np.linalg.svd(centred, full_matrices=False)
        projected = centred @ components[:2].T if len(components) > 1 else np.c_[centred @ components[0], np.zeros(len(centred))]
    else:
        projected = np.zeros((len(encodings), 2))
    points = axis.scatter(projected[:, 0], projected[:, 1], c=created, cmap="viridis", s=14)
    figure.colorbar(points, ax=axis, label="created at iteration")
    axis.set_title("encodings, 2 principal components", fontsize=9)
    figure.suptitle(f"the archive: {len(archive)} envs", fontsize=11)
    figure.tight_layout()
    return figure
