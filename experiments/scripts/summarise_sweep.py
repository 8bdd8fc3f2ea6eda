"""Markdown tables of a sweep's runs: test score at the start and the end, falls, iterations, time; then per algorithm.

    python experiments/scripts/summarise_sweep.py outputs/sweeps/quick
Scores as `poet plot compare` computes them (a population's agent chosen on held-out terrain seeds).
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import numpy as np  # noqa: E402

from poet.analysis.curves import test_curve  # noqa: E402
from poet.analysis.runs import read_labelled_runs  # noqa: E402

runs = read_labelled_runs(sys.argv[1:])
runs = [run for run in runs if not run["metrics"].empty]  # started, no iteration finished yet: skipped
for run in runs:
    run["distance"], run["falls"] = test_curve(run), test_curve(run, metric="falls")

print("| algorithm | seed | test distance: start -> end (max) | test falls: start -> end | iterations | charged env steps | wall time | archive | transfers (grid: samples kept) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for run in runs:
    distance, falls, metrics = run["distance"].value, run["falls"].value, run["metrics"]
    state = "" if run["finished"] else " (in progress)"
    print(f"| {run['algorithm']}{state} | {run['seed']} | {distance.iloc[0]:.2f} -> {distance.iloc[-1]:.2f} m "
          f"({distance.max():.2f}) | {falls.iloc[0]:.2f} -> {falls.iloc[-1]:.2f} | {len(metrics)} | "
          f"{metrics.env_steps.iloc[-1] / 1e6:.2f} M | {metrics.wall_time_s.iloc[-1] / 60:.1f} min | "
          f"{metrics.archive_size.iloc[-1]} | {metrics.transfers.sum()} |")

# Per algorithm (and variant), over its finished seeds: the mean +- std of the start and end test scores.
finished = [run for run in runs if run["finished"]]
labels = [run["label"] for run in finished]
print()
print("| algorithm | seeds | test distance: start -> end | test falls: end | charged env steps | wall time |")
print("| --- | --- | --- | --- | --- | --- |")
for label in dict.fromkeys(labels):
    group = [run for run, name in zip(finished, labels) if name == label]
    start = np.array([run["distance"].value.iloc[0] for run in group])
    end = np.array([run["distance"].value.iloc[-1] for run in group])
    falls = np.array([run["falls"].value.iloc[-1] for run in group])
    steps = np.array([run["metrics"].env_steps.iloc[-1] for run in group]) / 1e6
    minutes = np.array([run["metrics"].wall_time_s.iloc[-1] for run in group]) / 60
    print(f"| {label} | {len(group)} | {start.mean():.2f} -> {end.mean():.2f} +- {end.std():.2f} m | "
          f"{falls.mean():.2f} +- {falls.std():.2f} | {steps.mean():.2f} M | {minutes.mean():.1f} min |")
