"""Resume the medium sweep with issue 20's runs first: what `poet sweep --resume` does, in another order.

`poet sweep` runs seed by seed (all seven algorithms at seed 0, then seed 1, ...). Issue 20 needs only the
open generalist, domain randomisation and the levels, so they go first, all three seeds, then the teachers
seed by seed. Each run is seeded on its own and the run directory does not depend on the order (one or two
workers, first or last), so the order changes only when each result arrives. Run by run.sh with the pinned
worktree's package: python drive.py SWEEP_DIR CONFIG.json
"""
import json
import sys

from poet.sweep import Sweep
from poet.workers import make_pool

ALGORITHMS_IN_SWEEP = ["open-generalist", "random", "levels", "alp-gmm", "adr", "plr", "accel"]
FIRST = ["open-generalist", "random", "levels"]  # issue 20's comparison


def priority(run) -> tuple:
    if run.algorithm in FIRST:
        return (0, run.seed, FIRST.index(run.algorithm))
    return (1, run.seed, ALGORITHMS_IN_SWEEP.index(run.algorithm))


def main(out: str, config_path: str) -> int:
    config = json.loads(open(config_path).read())
    sweep = Sweep(out, algorithms=ALGORITHMS_IN_SWEEP, seeds=[0, 1, 2], budget="medium", config=config,
                  resume=True)  # refuses a sweep directory made with other arguments
    sweep.runs = sorted(sweep.runs, key=priority)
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
