"""What the commands of :mod:`dak.cli` share: the one line they print, the pictures they read, the marks' shape."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

#: the exit codes: a malformed input (one line naming it), and a failure of the work (a notebook, a bug)
EXIT_BAD_INPUT = 2
EXIT_FAILURE = 1


@dataclass(frozen=True)
class Command:
    """One command of ``dak``: its name, the line ``dak --help`` gives it, its example and notes (``dak NAME --help``
    ends with them), the function that adds its options to its parser and the one that runs it (returning the exit
    code)."""

    name: str
    summary: str
    example: str
    add_arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


class Parser(argparse.ArgumentParser):
    """argparse's parser, whose error is one line and exit code 2, without the usage noise."""

    def error(self, message: str) -> None:
        """Exit with code 2 and ``dak COMMAND: error: MESSAGE``, one line."""
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def say(command: str, text: str) -> None:
    """One line of ``dak COMMAND`` on standard error: what it wrote, a warning, a note."""
    print(f"dak {command}: {text}", file=sys.stderr)


def pictures(parser: argparse.ArgumentParser) -> None:
    """The pictures a command reads: photographs, or one video (``dak detect``, ``dak outline``)."""
    parser.add_argument(
        "images", type=Path, nargs="+", metavar="IMAGE", help="photographs (PNG, JPEG, TIFF), or one video"
    )


def marks_shape(parser: argparse.ArgumentParser, default: str | None) -> None:
    """``--shape round|any``, the marks' outline, for every command that finds marks. ``default`` is ``"round"``
    where no frame file is read (``dak detect``), or None where the frame file's ``marker.shape`` decides
    (``dak measure``), which is itself round unless the file says otherwise."""
    where = "round" if default is not None else "the frame file's marker.shape, round"
    parser.add_argument(
        "--shape",
        choices=["round", "any"],
        default=default,
        help="round: discs and beads, centred on their outline; any: tape bands, painted dots, stickers, at their "
        f"centroid (default: {where})",
    )
