"""``dak export``: the model as a C99 header for a controller (:mod:`dak.workflows.exporting`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from dak.cli.options import Command, say

_EXAMPLE = """example:
  dak export model.json --lang c -o dak_model.h --gripper-base-gap-mm 100

writes one C99 header (math.h and stdint.h only) with dak_angles, dak_relative_angles and
dak_shape, and with a gripper mount dak_opening and dak_pressure_for_opening; define DAK_REAL
as float before including it for single precision. See examples/controller/."""


def _arguments(parser: argparse.ArgumentParser) -> None:
    """The command's options."""
    parser.add_argument("model", type=Path, metavar="MODEL.json")
    parser.add_argument("--lang", required=True, choices=["c"], help="the language of the export (c: one C99 header)")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="HEADER.h", help="file to write")
    parser.add_argument(
        "--gripper-base-gap-mm",
        type=float,
        metavar="G",
        help="also export the opening of two opposed fingers with bases G mm apart (as dak.Gripper)",
    )
    parser.add_argument(
        "--pad-thickness-mm",
        type=float,
        default=0.0,
        metavar="T",
        help="gripping pads T mm thick on the bending side (default 0)",
    )
    parser.add_argument("--prefix", default="dak", help="prefix of the C names (default dak: dak_shape, DAK_N_LINKS)")


def _run(args: argparse.Namespace) -> int:
    from dak.workflows.exporting import export_file

    export_file(args.model, args.output, args.lang, args.gripper_base_gap_mm, args.pad_thickness_mm, args.prefix)
    if args.gripper_base_gap_mm is None:
        say("export", f"wrote {args.output}: the shape only, no gripper (examples/controller/shape_loop.c fits it)")
    else:
        say("export", f"wrote {args.output}: the shape and the gripper (examples/controller/controller.c fits it)")
    return 0


COMMAND = Command(
    "export", "write the model as a dependency-free C99 header for a controller", _EXAMPLE, _arguments, _run
)
