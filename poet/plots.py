"""Plots of run outputs."""

from __future__ import annotations

from pathlib import Path


def plot_pretrain_curve(metrics_csv, out_png, *, window: int = 10) -> Path:
    """Evaluation distance and reward against wall time and env steps, from a ``metrics.csv``.

    Thin lines are per iteration; thick lines are a centred rolling mean over
    ``window`` iterations.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    try:
        frame = pd.read_csv(metrics_csv)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise ValueError(f"cannot read metrics file {metrics_csv}: {error}") from None
    needed = {"wall_time_s", "env_steps", "eval_distance_m", "eval_reward", "mean_rollout_reward"}
    if not needed <= set(frame.columns) or frame.empty:
        raise ValueError(f"metrics file {metrics_csv} lacks rows or columns {sorted(needed - set(frame.columns))}")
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
            axis.set_xlabel(x_label)
            axis.set_ylabel(y_label)
            axis.grid(alpha=0.3)
    figure.suptitle(f"pre-training: {len(frame)} ARS iterations")
    figure.tight_layout()
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out_png, dpi=90)
    plt.close(figure)
    return out_png
