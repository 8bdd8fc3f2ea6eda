"""poet.records.run_events: the event writer's resume rule and the archive's spread picture, on hand-made files."""

import csv

import numpy as np

from poet.records.run_events import SPREAD_MARGIN, SPREAD_PANEL, NoEvents, RunEvents, archive_spread_image, run_events
from terrains import ENCODING_NAMES
from tests.helpers import event_scalars


def write_archive(path, envs):
    """An archive.csv of ``envs``: (encoding, created, status) each."""
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["env_id", *ENCODING_NAMES, "created", "status"])
        for env_id, (encoding, created, status) in enumerate(envs):
            writer.writerow([env_id, *encoding, created, status])


def pixel_of(panel: int, x: float, y: float) -> tuple[int, int]:
    """(row, column) of the point (x, y) of a panel, as archive_spread_image places it."""
    left, top = panel * (SPREAD_PANEL + 2 * SPREAD_MARGIN) + SPREAD_MARGIN, 2 * SPREAD_MARGIN
    return top + SPREAD_PANEL - round(y * SPREAD_PANEL), left + round(x * SPREAD_PANEL)


def test_the_spread_picture_puts_each_env_in_its_type_panel(tmp_path):
    path = tmp_path / "archive.csv"
    steps = [0, 0, 0.2, 0.8, 0, 0, 0, 0]  # steps height 0.2, side 0.8: panel 1
    stairs = [0, 0, 0, 0, 0, 0, 0.9, 0.1]  # panel 3
    write_archive(path, [(steps, 0, "active"), (stairs, 4, "retired")])
    image = archive_spread_image(path)
    assert image.dtype == np.uint8 and image.shape == (SPREAD_PANEL + 3 * SPREAD_MARGIN,
                                                       4 * (SPREAD_PANEL + 2 * SPREAD_MARGIN), 3)
    row, column = pixel_of(1, 0.2, 0.8)
    assert tuple(image[row, column]) != (255, 255, 255)  # an active env: a filled dot, the oldest dark
    assert image[row, column].sum() < 3 * 200
    row, column = pixel_of(3, 0.9, 0.1)
    assert tuple(image[row, column]) == (255, 255, 255)  # a retired env: a ring, its centre left white
    assert (image[row - 3:row + 4, column - 3:column + 4] != 255).any()
    row, column = pixel_of(0, 0.6, 0.8)  # no mountains env there (and off the grid lines)
    assert tuple(image[row, column]) == (255, 255, 255)


def test_an_empty_archive_is_still_a_picture(tmp_path):
    path = tmp_path / "archive.csv"
    write_archive(path, [])
    image = archive_spread_image(path)
    assert image.shape[2] == 3 and image.min() < 255  # the panels' frames and text


def test_a_resumed_writer_drops_the_steps_after_its_checkpoint(tmp_path):
    first = RunEvents(tmp_path)
    for step in (10, 20, 30):
        first.scalars({"steps/charged": step}, step)
    first.close()
    resumed = run_events(tmp_path, resumed_at_step=20)  # the checkpoint was at 20: 30 is written again
    resumed.scalars({"steps/charged": 31}, 30)
    resumed.close()
    assert event_scalars(tmp_path)["steps/charged"] == [(10, 10.0), (20, 20.0), (30, 31.0)]
    assert isinstance(run_events(tmp_path, enabled=False), NoEvents)


def test_every_tag_a_run_writes_carries_its_description_for_tensorboard(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from poet.records.run_events import describe

    events = RunEvents(tmp_path)
    for step in (10, 20):
        events.scalars({"test/handmade/distance_m": 1.2, "budget_test/handmade/distance_m": 1.3}, step)
    events.close()
    read = EventAccumulator(str(tmp_path))
    read.Reload()
    periodic = read.SummaryMetadata("test/handmade/distance_m").summary_description
    at_budget = read.SummaryMetadata("budget_test/handmade/distance_m").summary_description
    assert periodic.startswith("The periodic test") and at_budget.startswith("The test at the budget")
    assert "agents_at_budget" in at_budget and "closing line" in periodic  # the two told apart
    # Every tag the engine (poet.curricula.engine.loop's _iteration_scalars) and pre-training write has one.
    from poet.learner.pretrain import EVENT_TAGS
    from poet.records.budget import PURPOSES

    tags = [f"steps/{p}" for p in PURPOSES] + ["steps/charged", "rollout/objective_mean", "rollout/objective_max",
                                                "rollout/falls", "archive/size", "archive/active_envs",
                                                "archive/admitted", "archive/agents_replaced", "archive/spread",
                                                "time/loop_s", "teacher/anything",
                                                *(f"{g}/{n}" for g, n in EVENT_TAGS),
                                                *(f"{p}/{s}/{m}" for p in ("test", "budget_test")
                                                  for s in ("handmade", "broad") for m in ("distance_m", "success",
                                                                                            "falls"))]
    assert [tag for tag in tags if not describe(tag)] == []
