"""``dak shape``: joint positions and angles at typed pressures, as CSV (:mod:`dak.workflows.shaping`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dak.cli.options import Command, say
from dak.workflows import PRESSURE_UNITS

_EXAMPLE = """example:
  dak shape model.json --pressure 0.3 0.6 0.9

prints CSV: pressure_bar, joint, x_mm, y_mm, phi_deg, q_deg (joint 0 is A0, which has no link
angle). A pressure outside the calibrated range is refused unless --extrapolate is given.
A model fitted on a video sweep has two branches: --branch deflate for the way down (the
inflation's is the default, as the model file says); the output then has a branch column."""


def _arguments(parser: argparse.ArgumentParser) -> None:
    """The command's options."""
    parser.add_argument("model", type=Path, metavar="MODEL.json")
    given = parser.add_mutually_exclusive_group(required=True)
    given.add_argument("--pressure", "--pressure-bar", nargs="+", metavar="P", help="pressures in bar")
    for (
        key,
        name,
    ) in PRESSURE_UNITS.items():  # every unit a lab logs in, converted exactly (dak.io.inputs.PRESSURE_UNITS)
        if key != "bar":
            given.add_argument(
                f"--pressure-{key}",
                nargs="+",
                metavar="P",
                help=f"pressures in {name} (the output column is pressure_{key})",
            )
    parser.add_argument("--extrapolate", action="store_true", help="allow pressures outside the calibrated range")
    parser.add_argument(
        "-o",
        "--output",
        type=Path,
        metavar="SHAPE.csv",
        help="write the table to this file (nothing is written when the command refuses; `> file` would leave it empty)",
    )
    parser.add_argument(
        "--branch",
        metavar="inflate|deflate",
        help="the branch of a model fitted on a video sweep (default: the model file's, the inflation's)",
    )


def _run(args: argparse.Namespace) -> int:
    from dak.workflows.shaping import shape_from_file

    unit, texts = next(
        (key, getattr(args, "pressure" if key == "bar" else f"pressure_{key}"))
        for key in PRESSURE_UNITS
        if getattr(args, "pressure" if key == "bar" else f"pressure_{key}") is not None
    )
    shaped = shape_from_file(args.model, texts, unit, args.extrapolate, args.branch, output=args.output)
    if shaped.branches and args.branch is None:
        others = ", ".join(b for b in shaped.branches if b != shaped.branch)
        say("shape", f"the model has branches; using {shaped.branch}, its default (--branch {others} for the other)")
    if shaped.extrapolated:
        say("shape", f"warning: {shaped.extrapolated} is outside the calibrated range; extrapolating")
    if args.output is None:
        sys.stdout.write(shaped.csv)
    else:
        say("shape", f"wrote {args.output}")
    return 0


COMMAND = Command("shape", "print joint positions and angles as CSV", _EXAMPLE, _arguments, _run)
