"""Plots of run outputs."""

from __future__ import annotations

from pathlib import Path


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
        raise ValueError(f"cannot read metrics file {path}: {error}") from None
    if not METRICS_NEEDED <= set(frame.columns) or frame.empty:
        raise ValueError(f"metrics file {path} lacks rows or columns {sorted(METRICS_NEEDED - set(frame.columns))}")
    if keep is not None:
        if keep < 1 or keep > len(frame):
            raise ValueError(f"metrics file {path} has {len(frame)} iterations, cannot keep {keep}")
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
