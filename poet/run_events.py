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

import math
import os
from pathlib import Path


class RunEvents:
    """A run's event file: ``scalars`` and ``image`` at a step, ``flush`` before each checkpoint.

    Written synchronously with tensorboardX's own event writer and summaries (its ``SummaryWriter`` writes from
    a thread whose queue ``flush`` does not drain, so a kill could lose what came before a checkpoint).
    """

    enabled = True

    def __init__(self, run_dir, *, resumed_at_step: int | None = None):
        from tensorboardX.event_file_writer import EventsWriter

        # The process id in the name: an attempt resumed within the second of a killed one gets its own file.
        self.writer = EventsWriter(str(Path(run_dir) / "events"), filename_suffix=f".{os.getpid()}")
        if resumed_at_step is not None:  # readers drop the events at and past this step written before it
            from tensorboardX.proto.event_pb2 import Event, SessionLog

            self._write(Event(step=int(resumed_at_step) + 1, session_log=SessionLog(status=SessionLog.START)))
        self.flush()

    def _write(self, event) -> None:
        import time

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
                self._summary(scalar(tag, number), step)

    def image(self, tag: str, image, step: int) -> None:
        """An (height, width, 3) uint8 picture at ``step``."""
        from tensorboardX.summary import image as image_summary

        self._summary(image_summary(tag, image, dataformats="HWC"), step)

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


def archive_spread_image(archive_csv):
    """The archive's spread picture (``poet plot archive-spread``), small, as an (height, width, 3) array."""
    import matplotlib.pyplot as plt
    import numpy as np
    import pandas as pd

    from poet.analysis.plots import archive_spread_figure

    figure = archive_spread_figure(pd.read_csv(archive_csv), size=(8.0, 6.5))
    figure.set_dpi(72)
    figure.canvas.draw()
    image = np.asarray(figure.canvas.buffer_rgba())[..., :3].copy()
    plt.close(figure)
    return image
