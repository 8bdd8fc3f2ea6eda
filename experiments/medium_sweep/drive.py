"""Resume the medium sweep with issue 20's runs first: what `poet sweep --resume` does, in another order.

`poet sweep` runs seed by seed (all seven algorithms at seed 0, then seed 1, ...). Issue 20 needs only the
open generalist, domain randomisation and the levels, so they go first, all three seeds, then the teachers
seed by seed. Each run is seeded on its own and the run directory does not depend on the order (one or two
workers, first or last), so the order changes only when each result arrives. Run by run.sh with the pinned
worktree's package: python drive.py SWEEP_DIR (its arguments are the ones sweep.json stored)
"""
import csv
import json
import sys
from pathlib import Path

from poet.commands.sweep import Sweep
from poet.learner.workers import make_pool

FIRST = ["open-generalist", "random", "levels"]  # issue 20's comparison


def finished_without_checkpoint(run_dir: Path) -> bool:
    """A finished run whose checkpoint has left the tree: no checkpoint.npz and metrics.csv at the budget.
    The pinned package tells a finished run by its checkpoint only, and would start this one again. The same
    rule as main's ``poet.records.rundir.charged_without_checkpoint``, written again because this file runs with the
    pinned package, which does not have it."""
    if (run_dir / "checkpoint.npz").exists() or not (run_dir / "metrics.csv").is_file():
        return False
    budget = int(json.loads((run_dir / "run.json").read_text())["config"]["budget_env_steps"])
    with open(run_dir / "metrics.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    return bool(rows) and int(rows[-1]["env_steps"]) >= budget


def main(out: str) -> int:
    stored = json.loads((Path(out) / "sweep.json").read_text())
    sweep = Sweep(out, algorithms=stored["algorithms"], seeds=stored["seeds"], budget=stored["budget"],
                  config=stored["config"], resume=True)

    def priority(run) -> tuple:
        first = run.algorithm in FIRST
        order = FIRST if first else stored["algorithms"]
        return (0 if first else 1, run.seed, order.index(run.algorithm))

    sweep.runs = sorted((run for run in sweep.runs if not finished_without_checkpoint(Path(run.path))),
                        key=priority)
    pool = make_pool(workers=2)
    try:
        statuses = sweep.run_here(pool, progress=False)
    finally:
        pool.close()
    done = sum(s["status"] == "finished" for s in statuses)
    print(f"done: {done} of {len(statuses)} runs finished in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
