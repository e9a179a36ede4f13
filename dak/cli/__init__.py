"""Command-line interface: ``dak fit``, ``dak shape``, ``dak detect``, ``dak outline``, ``dak measure``,
``dak calibrate-camera``, ``dak export`` and ``dak report`` (also ``python -m dak``).

Each command is one module of this package (as pip's ``cli/`` keeps its commands), whose ``COMMAND``
(:class:`dak.cli.options.Command`) holds its name, summary, example, options and run; what they share (the one line they print, the pictures
they read, ``--shape``) is :mod:`dak.cli.options`. A new command is a new module and its name in :data:`COMMANDS`.
The command line parses arguments and prints lines; the work is done by :mod:`dak.workflows`.

Every malformed input ends with one line on standard error naming the file and, where it applies, the row and
column, a non-zero exit code, no traceback and no output file left behind.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from dak.cli.options import EXIT_BAD_INPUT, EXIT_FAILURE, Parser
from dak.core._lazy import attach
from dak.core.exceptions import DataError, OpeningError, ReportError, UsageError
from dak.workflows import error_line

#: the commands, in the order ``dak --help`` lists them: each a module of this package
COMMANDS = ("fit", "shape", "measure", "detect", "outline", "calibrate_camera", "export", "report")

__all__ = ["COMMANDS", "EXIT_BAD_INPUT", "EXIT_FAILURE", "main"]
__getattr__, __dir__ = attach(__name__, module_globals=globals())  # dak.cli.fit and the others, on first use


def _version() -> str:
    from dak import __version__

    return f"dak {__version__}"


def _parser() -> argparse.ArgumentParser:
    """The one parser of ``dak``: its options, then each command of :data:`COMMANDS` as a subcommand."""
    parser = Parser(
        prog="dak",
        description="DAK model of planar bending soft actuators: fit, shape, report.",
        epilog="examples:\n  dak fit ANGLES.csv --geometry GEOMETRY.json -o MODEL.json\n"
        "  dak shape MODEL.json --pressure 0.3 0.6\n"
        "  dak export MODEL.json --lang c -o dak_model.h\n"
        "  dak report --angles ANGLES.csv --geometry GEOMETRY.json --out DIR\n\n"
        "`dak COMMAND --help` describes each command.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=_version())
    parser.add_argument(
        "--debug",
        action="store_true",
        help="on an unexpected error (a bug), print its traceback after its one line (or set DAK_DEBUG=1)",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for name in COMMANDS:
        command = importlib.import_module(f"dak.cli.{name}").COMMAND
        one = sub.add_parser(
            command.name,
            help=command.summary,
            epilog=command.example,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        command.add_arguments(one)
        one.set_defaults(run=command.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``dak`` and ``python -m dak``; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        return args.run(args)
    except (DataError, UsageError, OpeningError) as exc:
        print(error_line(args.command, exc), file=sys.stderr)
        return EXIT_BAD_INPUT
    except ReportError as exc:
        print(error_line(args.command, exc), file=sys.stderr)
        return EXIT_FAILURE
    except BrokenPipeError:  # e.g. `dak shape ... | head`: the reader left, which is not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print(f"dak {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - one clear line instead of a traceback (with --debug, the traceback too)
        from dak.workflows import unexpected_error_text

        print(unexpected_error_text(args.command, exc, True if args.debug else None), file=sys.stderr)
        return EXIT_FAILURE
