"""``dak outline``: a finger without marks, its centreline (:mod:`dak.workflows.outlining`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from dak.cli.options import Command, pictures, say

_EXAMPLE = """example:
  dak outline photos/*.jpg --appearance bright --base 570,285 --toward -90 -o centreline.csv --overlay overlays/

writes each photograph's centreline from the base to the tip, every pixel of arc (image, s_px, u_px, v_px,
tangent_deg, width_px): the line midway between the finger's two edges, its direction counter-clockwise from +u
as seen (v up), in the same pixels as dak detect's. For one video: frame, time_s in place of image. The finger is
the region of its look (--appearance bright, dark, R,G,B or pick:U,V) that leaves its clamp at --base."""


def _arguments(parser: argparse.ArgumentParser) -> None:
    """The command's options."""
    pictures(parser)
    parser.add_argument(
        "--appearance",
        required=True,
        metavar="bright|dark|R,G,B|pick:U,V",
        help="the finger's look: brighter or darker than the background, its colour (0-255), or a pixel on it",
    )
    parser.add_argument(
        "--base",
        required=True,
        metavar="U,V",
        help="where the finger leaves its clamp: a pixel at the clamp's edge, on the finger",
    )
    parser.add_argument(
        "--toward",
        type=float,
        metavar="DEG",
        help="the direction it leaves in, counter-clockwise from +u as seen (v up): 90 up, -90 down; found by itself "
        "without it (give it for a finger clamped at its middle, one half each call)",
    )
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="CENTRELINE.csv")
    parser.add_argument(
        "--overlay", type=Path, metavar="DIR", help="one PNG per photograph: the region and the centreline"
    )


def _run(args: argparse.Namespace) -> int:
    from dak.workflows.outlining import outline_to_files

    found = outline_to_files(args.images, args.appearance, args.base, args.output, args.toward, args.overlay)
    table = found.table
    if "frame" in table.columns:
        lengths = table.groupby("frame")["s_px"].max()
        say(
            "outline",
            f"{len(lengths)} frames, centrelines {lengths.min():.0f}-{lengths.max():.0f} px; wrote {args.output}",
        )
        return 0
    lengths = table.groupby("image", sort=False)["s_px"].max()
    each = ", ".join(f"{lengths.get(Path(p).name, 0):.0f}" for p in args.images)
    say("outline", f"{len(args.images)} photographs, centrelines (px): {each}; wrote {args.output}")
    return 0


COMMAND = Command(
    "outline", "measure a finger without marks: its centreline from the base to the tip", _EXAMPLE, _arguments, _run
)
