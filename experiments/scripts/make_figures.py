"""Remake the figures in docs/ from the evidence in results/ (issue 20), with this version's plots.

Each figure is one `poet` command on a results/ folder (the commands the docs give, with the run directories
that were in outputs/ now in results/), or, for the robustness suites, `poet.commands.robustness.plot_test` on the
suite's `summary.csv`.  The comparison curves are this version's: the IQM over seeds x terrains with its
95% stratified bootstrap band, each run up to its budget.  Run from the repository's root:
    python experiments/scripts/make_figures.py [NAME_FILTER] [--into DIR]
With --into DIR, every figure and CSV goes under DIR (the same relative paths), to compare before replacing.
"""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
Q = "results/quick_sweep"
OG, CP, RANDOM = "results/flagship_long", "results/close_poet_long", "results/random_long"

FIGURES = {
    "docs/quick_comparison.png": ["plot", "compare", Q, "--csv", f"{Q}/quick_comparison.csv"],
    "docs/quick_comparison_per_terrain.png": ["plot", "compare", Q, "--per-terrain"],
    "docs/quick_comparison_without_plain_stairs.png": [
        "plot", "compare", Q, "--exclude-terrain", "stairs", "--exclude-terrain", "steep_stairs",
        "--exclude-terrain", "tall_stairs", "--csv", f"{Q}/quick_comparison_without_plain_stairs.csv"],
    "docs/generalist_step_comparison.png": [
        "plot", "compare", "results/generalist_step/batched", f"{Q}/open-generalist/seed_0", "results/generalist_step/batched_s1",
        f"{Q}/open-generalist/seed_1", "--csv", "results/generalist_step/generalist_step_comparison.csv"],
    "docs/tutorial/grid.png": ["plot", "compare", f"{Q}/specialists", f"{Q}/generalist"],
    "docs/tutorial/poet.png": ["plot", "compare", f"{Q}/close-poet", f"{Q}/open-poet"],
    "docs/tutorial/open_generalist.png": ["plot", "compare", *[f"{Q}/{a}" for a in (
        "specialists", "generalist", "close-poet", "open-poet", "open-generalist")]],
    "docs/tutorial/open_generalist_spread.png": ["plot", "archive", f"{Q}/open-generalist/seed_0"],
    "docs/tutorial/open_poet_spread.png": ["plot", "archive", f"{Q}/open-poet/seed_2"],
    "docs/tutorial/open_generalist_archive.png": ["archive", f"{Q}/open-generalist/seed_0", "--top", "12",
                                                  "--render"],
    "docs/tutorial/open_poet_archive.png": ["archive", f"{Q}/open-poet/seed_2", "--top", "12", "--render"],
    "docs/flagship_open_generalist/test_distance.png": ["plot", "compare", OG],
    "docs/flagship_open_generalist/test_falls.png": ["plot", "compare", OG, "--metric", "falls"],
    "docs/flagship_open_generalist/beside_the_quick_runs.png": [
        "plot", "compare", OG, Q, "--log-x", "--csv", f"{OG}/beside_the_quick_runs.csv"],
    "docs/flagship_open_generalist/archive_spread.png": ["plot", "archive", OG],
    "docs/flagship_open_generalist/archive_active.png": ["archive", OG, "--status", "active", "--top", "16",
                                                         "--render"],
    "docs/random_long/beside_the_flagship.png": ["plot", "compare", OG, CP, RANDOM, "--csv",
                                                 f"{RANDOM}/beside_the_flagship.csv"],
    "docs/random_long/beside_the_flagship_falls.png": ["plot", "compare", OG, CP, RANDOM, "--metric", "falls"],
    "docs/random_long/per_terrain.png": ["plot", "compare", OG, RANDOM, "--per-terrain", "--csv",
                                         f"{RANDOM}/per_terrain.csv"],
    "docs/close_poet_long/beside_the_flagship.png": ["plot", "compare", OG, CP, "--csv",
                                                     f"{CP}/beside_the_flagship.csv"],
    "docs/close_poet_long/beside_the_flagship_falls.png": ["plot", "compare", OG, CP, "--metric", "falls"],
    "docs/close_poet_long/per_terrain.png": ["plot", "compare", OG, CP, "--per-terrain", "--csv",
                                             f"{CP}/per_terrain.csv"],
}
ROBUSTNESS = {"results/robustness_quick": "docs/robustness_quick", "results/robustness_quick_s0": "docs/robustness_quick_s0",
              "results/robustness_flagship": "docs/robustness_flagship"}


def command(out: str, args: list, into: str = "") -> list:
    """The poet command that writes ``out``: --out FILE, or after --render; its files under ``into``."""
    def moved(path):
        return str(Path(into) / path) if into else path
    args = [moved(a) if i and args[i - 1] == "--csv" else a for i, a in enumerate(args)]
    if args[-1] == "--render":
        return ["poet", *args, moved(out)]
    return ["poet", *args, "--out", moved(out)]


if __name__ == "__main__":
    import pandas as pd

    from poet.commands.robustness import plot_test

    argv = sys.argv[1:]
    into = ""
    if "--into" in argv:
        into = argv[argv.index("--into") + 1]
        del argv[argv.index("--into"): argv.index("--into") + 2]
    wanted = argv[0] if argv else ""
    for out, args in FIGURES.items():
        if wanted in out:
            # Every run here was made before issue 20, with no test at its budget: draw its tests past it too.
            line = command(out, args + ["--past-budget"] if args[:2] == ["plot", "compare"] else args, into)
            (ROOT / line[-1]).parent.mkdir(parents=True, exist_ok=True)
            print(" ".join(line), flush=True)
            subprocess.run(line, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    for source, figures in ROBUSTNESS.items():
        if wanted in figures:
            summary = pd.read_csv(ROOT / source / "summary.csv", keep_default_na=False)  # variant "" stays ""
            for test in dict.fromkeys(summary["test"]):
                print(f"plot_test({source}/summary.csv, {test!r}) -> {figures}/robustness_{test}.png", flush=True)
                target = ROOT / into / figures / f"robustness_{test}.png" if into else ROOT / figures / f"robustness_{test}.png"
                target.parent.mkdir(parents=True, exist_ok=True)
                plot_test(summary, test, target)
