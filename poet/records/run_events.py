"""TensorBoard event files of a run, in its run directory, written as the run goes (tensorboardX).

``tensorboard --logdir DIR`` then shows the runs under ``DIR`` side by side (a sweep's as
``ALGORITHM/seed_S``), live.  The step of every value is the run's charged env steps (a pre-training run's
env steps), so runs compare at equal cost, as ``poet compare`` does.

A run writes an iteration's values, and flushes them, before that iteration's checkpoint; a resumed run
opens its writer with ``purge_step`` one past the checkpoint's steps, so that readers that honour it
(TensorBoard does) drop what a killed attempt wrote past the checkpoint: a resumed run's curves continue
without a step twice and without a gap.
"""

from __future__ import annotations

import fnmatch
import math
import os
import time
from pathlib import Path

import numpy as np

from terrains import ENCODING_NAMES

_TEST_SCORES = {"distance_m": "the mean distance walked in 7 s (m), over the terrains, of the agent that answers for "
                "each terrain (for a population, chosen on held-out terrain seeds)",
                "success": "the share of answering episodes upright at the end and at least 1 m forward (the "
                "toolkit's success rule)",
                "falls": "the share of answering episodes that fell"}
# What each tag means, shown by TensorBoard under the chart's information icon: (pattern, text), first match.
TAG_DESCRIPTIONS = (
    *((f"test/*/{score}", f"The periodic test of the run's agents (every test_every iterations and once more after "
                          f"the last iteration): {text}. The run's closing line prints the hand-made set's last one, "
                          "taken one iteration past the budget.")
      for score, text in _TEST_SCORES.items()),
    *((f"budget_test/*/{score}", f"The test at the budget: the agents of the last iteration that ended within "
                                 f"budget_env_steps (saved in agents_at_budget/, what poet final-test scores), on "
                                 f"the whole test set: {text}. Runs compare at equal cost here, not at the last "
                                 "test.") for score, text in _TEST_SCORES.items()),
    ("steps/charged", "All env steps charged to the run so far (the x axis of every chart)."),
    ("steps/test", "Env steps spent on tests, which the budget does not charge."),
    ("steps/*", "Env steps charged to this purpose so far."),
    ("rollout/objective_*", "The ARS rollouts of the iteration: the training objective per episode (the reward with "
                            "the fall penalty and the progress term), mean or best."),
    ("rollout/reward_*", "The ARS rollouts of the iteration: the env reward per episode, mean or best."),
    ("rollout/falls", "The ARS rollouts of the iteration that fell."),
    ("archive/size", "Environments in the run's archive (all it has made)."),
    ("archive/active_envs", "Environments the teacher trains on now."),
    ("archive/admitted", "Environments added to the archive in the iteration."),
    ("archive/agents_replaced", "Agents replaced in the iteration (a transfer, or a new member of a population)."),
    ("archive/spread", "The archive over the encoding space, one panel per terrain type (its two parameters); "
                       "filled dots train now, rings are retired."),
    ("time/loop_s", "Seconds of the run's loop so far (a resumed run's earlier attempts included)."),
    ("teacher/*", "The teacher's own progress numbers (also in its progress.csv)."),
    ("eval/*", "Pre-training's evaluation episodes of the current policy."),
    ("ars/*", "Pre-training's ARS settings and spread of rewards at the iteration."),
    ("train/*", "Pre-training's training episodes' settings."),
)


def describe(tag: str) -> str:
    """The description of ``tag`` (TAG_DESCRIPTIONS), or an empty string."""
    return next((text for pattern, text in TAG_DESCRIPTIONS if fnmatch.fnmatchcase(tag, pattern)), "")


class RunEvents:
    """A run's event file: ``scalars`` and ``image`` at a step, ``flush`` before each checkpoint.

    Written synchronously with tensorboardX's own event writer and summaries (its ``SummaryWriter`` writes from
    a thread whose queue ``flush`` does not drain, so a kill could lose what came before a checkpoint).
    """

    enabled = True

    def __init__(self, run_dir, *, resumed_at_step: int | None = None):
        from tensorboardX.event_file_writer import EventsWriter

        # The name holds the second it was opened (tensorboardX's part); the nanoseconds and the process id
        # after it give an attempt resumed within that second its own file, which sorts after the first.
        self.writer = EventsWriter(str(Path(run_dir) / "events"),
                                   filename_suffix=f".{time.time_ns()}.{os.getpid()}")
        if resumed_at_step is not None:  # readers drop the events at and past this step written before it
            from tensorboardX.proto.event_pb2 import Event, SessionLog

            self._write(Event(step=int(resumed_at_step) + 1, session_log=SessionLog(status=SessionLog.START)))
        self.described: set[str] = set()  # tags whose description this file holds (with their first value)
        self.flush()

    def _write(self, event) -> None:
        event.wall_time = time.time()
        self.writer.write_event(event)

    def _summary(self, summary, step: int) -> None:
        from tensorboardX.proto.event_pb2 import Event

        self._write(Event(summary=summary, step=int(step)))

    def scalars(self, values: dict, step: int) -> None:
        """Each finite number of ``values`` ({tag: value}) at ``step``; blanks and NaNs are left out."""
        from tensorboardX.summary import scalar

        for tag, value in values.items():
            if value is None or value == "":
                continue
            number = float(value)
            if math.isfinite(number):
                text = "" if tag in self.described else describe(tag)
                self.described.add(tag)
                self._summary(scalar(tag, number, summary_description=text), step)

    def image(self, tag: str, image, step: int) -> None:
        """An (height, width, 3) uint8 picture at ``step``."""
        from tensorboardX.summary import image as image_summary

        summary = image_summary(tag, image, dataformats="HWC")
        if tag not in self.described:
            self.described.add(tag)
            summary.value[0].metadata.summary_description = describe(tag)
        self._summary(summary, step)

    def flush(self) -> None:
        self.writer.flush()

    def close(self) -> None:
        self.writer.close()


class NoEvents:
    """What a run writes with ``--no-tensorboard``: nothing."""

    enabled = False

    def scalars(self, values: dict, step: int) -> None:
        pass

    def image(self, tag: str, image, step: int) -> None:
        pass

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass


def run_events(run_dir, *, enabled: bool = True, resumed_at_step: int | None = None):
    """The run's writer, or one that writes nothing.  ``resumed_at_step``: the steps of the checkpoint a run
    resumes from (-1 for a run that starts again after a kill before its first checkpoint)."""
    return RunEvents(run_dir, resumed_at_step=resumed_at_step) if enabled else NoEvents()


# The spread picture's panels: each terrain type's two parameters (x, y) in the encoding's order.
SPREAD_PANEL = 150  # pixels per side of a panel's plot area
SPREAD_MARGIN = 24


def archive_spread_image(archive_csv):
    """The archive's spread over the encoding space as a small picture, an (height, width, 3) uint8 array: one
    panel per terrain type, its two parameters on [0, 1] (the first across, the second up), an env as a dot
    coloured by the iteration it was created at (viridis, dark the first), retired envs hollow.

    Drawn with Pillow, not matplotlib: a run draws it at every test, and a matplotlib figure of the archive costs
    more than a tiny run's training."""
    import matplotlib
    import pandas as pd
    from PIL import Image, ImageDraw

    archive = pd.read_csv(archive_csv)
    encodings = archive[list(ENCODING_NAMES)].to_numpy(dtype=float)
    created = archive["created"].to_numpy(dtype=float)
    retired = (archive["status"] == "retired").to_numpy()
    first, last = (int(created.min()), int(created.max())) if len(created) else (0, 0)
    colours = matplotlib.colormaps["viridis"]((created - first) / max(last - first, 1))
    side, margin = SPREAD_PANEL, SPREAD_MARGIN
    width, height = 4 * (side + 2 * margin), side + 3 * margin
    image = Image.new("RGB", (width, height), "white")
    draw = ImageDraw.Draw(image)
    draw.text((margin, 2), f"the archive: {len(archive)} envs (colour: created at iteration {first} to {last})",
              fill="black")
    for panel in range(4):
        left, top = panel * (side + 2 * margin) + margin, 2 * margin
        x_name, y_name = ENCODING_NAMES[2 * panel], ENCODING_NAMES[2 * panel + 1]
        draw.rectangle((left, top, left + side, top + side), outline=(120, 120, 120))
        for tick in (0.25, 0.5, 0.75):
            offset = int(tick * side)
            draw.line((left + offset, top, left + offset, top + side), fill=(230, 230, 230))
            draw.line((left, top + offset, left + side, top + offset), fill=(230, 230, 230))
        kind = x_name.split("_")[0]
        draw.text((left, top - 12), f"{kind}: x {x_name[len(kind) + 1:]}, y {y_name[len(kind) + 1:]}", fill="black")
        for point in np.argsort(created, kind="stable"):  # the newest on top
            x = left + int(round(np.clip(encodings[point, 2 * panel], 0, 1) * side))
            y = top + side - int(round(np.clip(encodings[point, 2 * panel + 1], 0, 1) * side))
            colour = tuple(int(255 * c) for c in colours[point][:3])
            box = (x - 3, y - 3, x + 3, y + 3)
            draw.ellipse(box, outline=colour, fill=None if retired[point] else colour)
    return np.asarray(image, dtype=np.uint8).copy()
