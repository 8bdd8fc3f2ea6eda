"""Markdown tables of a sweep's runs: test score at the start and the end, falls, iterations, time; then per algorithm.

    python docs/scripts/summarise_sweep.py outputs/sweeps/quick
Scores as `poet plot compare` computes them (a population's agent chosen on held-out terrain seeds).
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import numpy as np  # noqa: E402

from poet.analysis import find_runs, label_runs, read_run, test_curve  # noqa: E402

print("| algorithm | seed | test distance: start -> end (max) | test falls: start -> end | iterations | charged env steps | wall time | archive | transfers (grid: samples kept) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for path in find_runs(sys.argv[1:]):
    run = read_run(path)
    distance, falls, metrics = test_curve(run), test_curve(run, metric="falls"), run["metrics"]
    if metrics.empty:  # started, no iteration finished yet
        continue
    state = "" if run["finished"] else " (in progress)"
    print(f"| {run['algorithm']}{state} | {run['seed']} | {distance.value.iloc[0]:.2f} -> {distance.value.iloc[-1]:.2f} m "
          f"({distance.value.max():.2f}) | {falls.value.iloc[0]:.2f} -> {falls.value.iloc[-1]:.2f} | {len(metrics)} | "
          f"{metrics.env_steps.iloc[-1] / 1e6:.2f} M | {metrics.wall_time_s.iloc[-1] / 60:.1f} min | "
          f"{metrics.archive_size.iloc[-1]} | {metrics.transfers.sum()} |")

# Per algorithm (and variant), over its finished seeds: the mean +- std of the start and end test scores.
runs = [read_run(path) for path in find_runs(sys.argv[1:])]
runs = [run for run in runs if run["finished"] and not run["metrics"].empty]
labels = label_runs(runs)
print()
print("| algorithm | seeds | test distance: start -> end | test falls: end | charged env steps | wall time |")
print("| --- | --- | --- | --- | --- | --- |")
for label in dict.fromkeys(labels):
    group = [run for run, name in zip(runs, labels) if name == label]
    start = np.array([test_curve(run).value.iloc[0] for run in group])
    end = np.array([test_curve(run).value.iloc[-1] for run in group])
    falls = np.array([test_curve(run, metric="falls").value.iloc[-1] for run in group])
    steps = np.array([run["metrics"].env_steps.iloc[-1] for run in group]) / 1e6
    minutes = np.array([run["metrics"].wall_time_s.iloc[-1] for run in group]) / 60
    print(f"| {label} | {len(group)} | {start.mean():.2f} -> {end.mean():.2f} +- {end.std():.2f} m | "
          f"{falls.mean():.2f} +- {falls.std():.2f} | {steps.mean():.2f} M | {minutes.mean():.1f} min |")
