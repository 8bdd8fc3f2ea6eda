"""The ``poet`` command line: one module per command group, each with its parsers beside its handlers
(``add_parsers``), the flags several commands share in ``common``."""

from __future__ import annotations

import os
import signal
import sys

from poet.cli import archive, bench, compare, episodes, policy, pretrain, report, robustness, runs, terrain, tune
from poet.cli.common import OneLineParser

# Bad input (a file, a flag, a config, a run directory, a policy, an encoding) is printed as one line with exit
# status 2; these are the classes that say so.  Any other exception is a bug and keeps its traceback.  They are
# looked up among the modules already imported (an error can only come from a loaded one), so that `poet --help`
# does not import PyBullet and Ray.
INPUT_ERRORS = (
    ("poet.cli.common", "UserError"),
    ("poet.records.config", "ConfigError"),
    ("poet.records.rundir", "RunDirectoryError"),
    ("poet.curricula.interface.state", "StateError"),
    ("poet.curricula.interface.registry", "TeacherUnavailable"),
    ("poet.analysis.runs", "AnalysisError"),
    ("poet.commands.sweep", "SweepError"),
    ("poet.commands.robustness", "RobustnessError"),
    ("poet.learner.workers", "ClusterError"),
    ("poet.commands.tune", "TuneError"),
    ("policies.files", "PolicyFileError"),
    ("envs.errors", "EnvSettingsError"),
    ("envs.libm", "LibmMismatch"),
    ("terrains.generate", "EncodingError"),
    ("terrains.test_set", "TerrainFileError"),
)


def is_input_error(error: BaseException) -> bool:
    return any(module in sys.modules and isinstance(error, getattr(sys.modules[module], name))
               for module, name in INPUT_ERRORS)


def build_parser() -> OneLineParser:
    parser = OneLineParser(prog="poet", description="Open-ended curriculum learning of legged locomotion.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    plot = commands.add_parser("plot", help="plots of run outputs").add_subparsers(
        dest="plot_command", required=True, metavar="SUBCOMMAND")
    terrain.add_parsers(commands)
    episodes.add_parsers(commands)
    pretrain.add_parsers(commands, plot)
    runs.add_parsers(commands)
    compare.add_parsers(commands, plot)
    archive.add_parsers(commands, plot)
    report.add_parsers(commands)
    policy.add_parsers(commands)
    robustness.add_parsers(commands)
    bench.add_parsers(commands)
    tune.add_parsers(commands)
    return parser


def main(argv=None) -> int:
    if argv is None:  # the command itself, not a call from Python: glibc's maths pinned for the run (envs.libm)
        from envs import libm

        libm.pin_by_reexec()
        # SIGTERM (kill PID) as an exit: the run's finally blocks and Ray's exit hook then shut down the Ray it
        # started, workers included, which would otherwise outlive it in process groups of their own.
        signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    args = build_parser().parse_args(argv)
    try:
        code = args.handler(args)
        sys.stdout.flush()  # here, so that a reader gone away is caught below, not at the interpreter's exit
        return code
    except BrokenPipeError:  # the reader went away (`poet archive RUN | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except KeyboardInterrupt:
        print("poet: interrupted", file=sys.stderr)
        return 130
    except Exception as error:
        if not is_input_error(error):
            raise
        print(f"poet: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
