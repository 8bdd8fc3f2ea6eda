"""What the commands share: the one-line input error, the parent parsers of the flags several commands take,
and small readers of the user's input."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

# What a command that reads runs takes (poet.records.run_folders), and how an arm is named.
DIRS_HELP = ("a run directory, a sweep, a folder of runs (its seeds: the arm is named by the folder) or a folder "
             "of arms (each a folder of runs, named by its folder)")
LABEL_HELP = ("name every run under the DIR at this place in the list (give one per DIR, in order) instead of by "
              "its folder or algorithm")


class UserError(Exception):
    """Bad input from the user: printed as one line, exit status 2."""


class OneLineParser(argparse.ArgumentParser):
    """A parser whose usage errors (a missing argument, a value outside its choices) are one line and exit
    status 2, as every other bad input is; ``--help`` still gives the whole usage."""

    def error(self, message):
        self.exit(2, f"poet: error: {self.prog}: {message}\n")


def parent(*flags) -> argparse.ArgumentParser:
    """A parent parser of the named shared flags (``FLAGS``), for ``add_parser(..., parents=[...])``."""
    shared = argparse.ArgumentParser(add_help=False)
    for flag in flags:
        args, kwargs = FLAGS[flag]
        shared.add_argument(*args, **kwargs)
    return shared


FLAGS = {
    "workers": (("--workers",), dict(type=int, help="rollout workers (default: one per core)")),
    "address": (("--address",), dict(help="join a Ray cluster at HOST:PORT instead of starting Ray here")),
    "local": (("--local",), dict(action="store_true", help="run rollouts in this process, without Ray")),
    "json": (("--json",), dict(action="store_true", help="print one JSON object")),
    "no-progress": (("--no-progress",), dict(action="store_true", help="no progress bars")),
    "no-tensorboard": (("--no-tensorboard",), dict(action="store_true",
                                                   help="write no TensorBoard event files into the run directory")),
    "resume": (("--resume",), dict(action="store_true", help="continue the run in --out where it stopped")),
    "seed": (("--seed",), dict(type=int, default=0, help="seed (default 0)")),
}


def cluster() -> argparse.ArgumentParser:
    """Where rollouts run: ``--workers``, ``--address``, ``--local``."""
    return parent("workers", "address", "local")


def budget_names() -> list[str]:
    from poet.records.budget import BUDGETS

    return list(BUDGETS)


def write_csv(frame, path) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    frame.to_csv(path, index=False)


def parse_encoding(text: str) -> list[float]:
    from terrains import EncodingError, validate_encoding

    try:
        values = [float(part) for part in text.replace(" ", "").split(",") if part != ""]
    except ValueError:
        raise UserError(f"encoding {text!r} must be 8 comma-separated numbers in [0, 1]") from None
    try:
        return [float(v) for v in validate_encoding(values)]
    except EncodingError as error:
        raise UserError(str(error)) from None


def read_config_object(path, what: str) -> dict:
    """A JSON object from the file ``path`` (a one-line error naming it as ``what`` otherwise)."""
    from poet.records.config import read_config_file

    return read_config_file(path, what)


def print_report(result: dict, as_json: bool) -> int:
    if as_json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:<24}{value}")
    return 0
