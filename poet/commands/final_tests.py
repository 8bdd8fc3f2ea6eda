"""A run's agents at its budget on many more test episodes than its own test: ``final_test.csv``.

A run's budget test scores ``agents_at_budget/`` on each hand-made terrain's
``test_terrain_seeds`` terrain seeds and on each broad terrain once, with
``test_episodes`` episodes each (48 and 120 episodes at ``medium``); one
terrain seed's height map can move a mean by a tenth of a metre, so the
final agents of a comparison are scored again here on ``handmade_seeds``
terrain seeds per hand-made terrain, ``broad_seeds`` per broad terrain and
``hard_seeds`` per terrain of the hard set (``runs/test_set_hard.json``, the
package's, which no run is tested on while it trains), ``episodes`` each,
by the run's own test function (``HeldOutTests.run``,
with the run's seed, config and test sets from its ``run.json``).  The
rows (``TEST_COLUMNS``, at the budget test's iteration and env steps) go
to ``final_test.csv``, written whole or not at all; ``poet compare
--final`` reads them instead of ``test.csv``.  The defaults, 8 x 2 on the
12 hand-made terrains, 2 x 2 on the 60 broad ones and 3 x 2 on the 24 hard
ones, give 192, 240 and 144 distinct episodes per agent.  A file taken
before the hard set existed (no ``hard`` rows, otherwise the same settings)
is extended by the hard set's rows, not scored again.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
from pathlib import Path

from poet.curricula.engine.heldout import HeldOutTests
from poet.curricula.engine.run_config import resolve
from poet.curricula.parts.population import Agent
from poet.records.config import ConfigError
from poet.records.rundir import FINAL_TEST, RunDirectoryError, read_run_json, start_csv
from poet.records.scores import TEST_COLUMNS, FinalTestSettings, settings_of, success  # noqa: F401 (the command's names)
from policies.files import PolicyFileError, load_policy
from terrains.test_set import named_test_set

AGENTS_AT_BUDGET = "agents_at_budget"


class FinalTestError(RunDirectoryError):
    """A run that cannot be scored, or whose final test was taken with other settings; one line."""


def agents_at_budget(run_dir) -> tuple[list[Agent], int, int]:
    """(the agents of ``run_dir``'s budget test, their iteration, their env steps); FinalTestError if the run has
    not reached its budget (no ``agents_at_budget/``) or a policy file there is unusable."""
    files = sorted((Path(run_dir) / AGENTS_AT_BUDGET).glob("*.npz"))
    if not files:
        raise FinalTestError(f"{run_dir} has no {AGENTS_AT_BUDGET}/: it has not reached its budget yet")
    agents, marks = [], set()
    for path in files:
        try:
            params, stats, metadata = load_policy(path)
        except PolicyFileError as error:
            raise FinalTestError(str(error)) from None
        agents.append(Agent(path.stem, params, stats, origin=str(path)))
        marks.add((int(metadata.get("iteration", -1)), int(metadata.get("env_steps", -1))))
    if len(marks) != 1 or min(marks)[0] < 0:
        raise FinalTestError(f"{run_dir}/{AGENTS_AT_BUDGET}: the agents do not say one iteration and env steps")
    (iteration, env_steps), = marks
    return agents, iteration, env_steps


def taken_settings(path) -> FinalTestSettings | None:
    """The settings a ``final_test.csv`` was taken with, read off its rows; None if it does not exist."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        return None
    try:
        return settings_of(pd.read_csv(path))
    except (OSError, ValueError, KeyError, pd.errors.ParserError, pd.errors.EmptyDataError) as error:
        raise FinalTestError(f"{path} is unreadable ({error}); delete it to score the run again") from None


def final_test(run_dir, pool, settings: FinalTestSettings = FinalTestSettings()) -> dict:
    """Score ``run_dir``'s agents at its budget into ``final_test.csv``; skipped when one with ``settings`` is
    there already, extended by the hard set when one lacks only that.  Returns ``{"run", "skipped", "episodes",
    "distance", "falls", "success"}`` (the last three over every episode of the file, all agents, all sets)."""
    import pandas as pd

    run_dir = Path(run_dir)
    out = run_dir / FINAL_TEST
    taken = taken_settings(out)
    extend = (taken is not None and taken != settings and taken.hard_seeds == 0
              and dataclasses.replace(taken, hard_seeds=settings.hard_seeds) == settings)
    if taken is not None and taken != settings and not extend:
        raise FinalTestError(f"{out} was taken with {dataclasses.asdict(taken)}, not {dataclasses.asdict(settings)}; "
                             "delete it to score the run again with these")
    if taken is None or extend:
        info = read_run_json(run_dir, required=("seed", "budget", "config", "test_set", "broad_test_set"))
        agents, iteration, env_steps = agents_at_budget(run_dir)
        try:
            config, _ = resolve(info["budget"], info["config"])
        except ConfigError as error:
            raise FinalTestError(f"{run_dir}/run.json: {error}") from None
        config = dataclasses.replace(config, test_episodes=settings.episodes)
        temporary = run_dir / f".{FINAL_TEST}.tmp"
        hard = [("hard", terrain, settings.hard_seeds) for terrain in named_test_set("hard")] \
            if settings.hard_seeds else []
        if extend:
            shutil.copyfile(out, temporary)
            terrains = hard
        else:
            start_csv(temporary, TEST_COLUMNS)
            terrains = ([("handmade", terrain, settings.handmade_seeds) for terrain in info["test_set"]]
                        + [("broad", terrain, settings.broad_seeds) for terrain in info["broad_test_set"]] + hard)
        tests = HeldOutTests(config=config, seed=int(info["seed"]), handmade=info["test_set"],
                             broad=info["broad_test_set"], path=temporary)
        try:
            tests.run(pool, agents, iteration=iteration, env_steps=env_steps, at_budget=True, terrains=terrains)
        except BaseException:
            temporary.unlink(missing_ok=True)
            raise
        os.replace(temporary, out)
    rows = pd.read_csv(out)
    return {"run": run_dir, "skipped": taken == settings, "extended": extend, "episodes": len(rows),
            "distance": float(rows["distance_m"].mean()), "falls": int(rows["fell"].sum()),
            "success": float(success(rows["distance_m"], rows["fell"]).mean())}
