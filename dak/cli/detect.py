"""``dak detect``: the marks or tags in photographs or a video, not yet named (:mod:`dak.workflows.measuring`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from dak.cli.options import Command, marks_shape, pictures, say

_EXAMPLE = """example:
  dak detect data/examples/photos/*.jpg --appearance 220,40,40 -o detections.csv --overlay overlays/

writes every marker found in each photograph (image, u_px, v_px, radius_px, score), not yet named;
the pixel (0, 0) is the centre of the top-left pixel. For one video (.mp4, .mov, ...): frame, time_s,
u_px, v_px, radius_px, score, the markers followed from frame to frame. --appearance is dark, bright, a rough colour
R,G,B (0-255) or pick:U,V (a pixel on one mark), from which the marks' colour is learned in the photograph (a video:
its first frame); --diameter-px a rough guess of the markers' size (+-30 %), found by itself without it; --count N
how many marks there are."""


def _arguments(parser: argparse.ArgumentParser) -> None:
    """The command's options."""
    pictures(parser)
    parser.add_argument(
        "--appearance",
        required=True,
        metavar="dark|bright|R,G,B|pick:U,V|aruco",
        help="the markers' look: darker or brighter than around them, a rough colour (0-255), or a pixel on one "
        "mark (the colour is learned from the photograph from there); aruco: printed ArUco or AprilTag 36h11 tags "
        "(aruco:4X4_50 names the dictionary), written with their id and rotation angle_deg",
    )
    parser.add_argument("--diameter-px", type=float, metavar="D", help="a rough guess of their diameter in pixels")
    parser.add_argument(
        "--count",
        type=int,
        metavar="N",
        help="how many marks there are: the N most mark-like are kept (sizes may differ up to 2.5 times), and a "
        "line says where fewer stand out",
    )
    marks_shape(parser, "round")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="DETECTIONS.csv")
    parser.add_argument(
        "--overlay",
        type=Path,
        metavar="DIR",
        help="one PNG per photograph with the detections; a video: one, its marks' paths",
    )


def _run(args: argparse.Namespace) -> int:
    from dak.workflows.measuring import detect_to_files

    found = detect_to_files(
        args.images, args.appearance, args.output, args.diameter_px, args.overlay, args.shape, args.count
    )
    for note in found.notes:
        say("detect", note)
    what = "tags" if "id" in found.table.columns else "markers"
    if "frame" in found.table.columns:
        frames = found.table["frame"].nunique()
        say("detect", f"{len(found.table)} {what} in {frames} frames; wrote {args.output}")
        return 0
    counts = found.table.groupby("image", sort=False).size()
    each = ", ".join(f"{counts.get(Path(p).name, 0)}" for p in args.images)
    say("detect", f"{len(args.images)} photographs, {what} found: {each}; wrote {args.output}")
    return 0


COMMAND = Command("detect", "find the markers in photographs, without naming them", _EXAMPLE, _arguments, _run)
