"""``dak calibrate-camera``: the lens from photographs of a checkerboard (:mod:`dak.workflows.measuring`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from dak.cli.options import Command, say

_EXAMPLE = """example:
  dak calibrate-camera data/examples/lens/board_*.jpg --inner-corners 9x6 --square-mm 10 -o CAMERA.json

calibrates the lens (OpenCV's pinhole model with radial and tangential distortion) from 10 or so
photographs of a flat checkerboard in different positions and tilts, all of one size, taken with the
camera and zoom of the measurement; prints the RMS reprojection error. --inner-corners counts the
corners where four squares meet (a board of 10 x 7 squares has 9 x 6)."""


def _arguments(parser: argparse.ArgumentParser) -> None:
    """The command's options."""
    parser.add_argument("boards", type=Path, nargs="+", metavar="BOARD_IMAGE", help="photographs of the board")
    parser.add_argument("--inner-corners", required=True, metavar="COLSxROWS", help="e.g. 9x6")
    parser.add_argument("--square-mm", type=float, required=True, metavar="S", help="a square's side in mm")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="CAMERA.json")
    parser.add_argument(
        "--fix-principal-point",
        action="store_true",
        help="hold the principal point at the frame's centre (when the views cannot fix it: boards near the centre)",
    )
    parser.add_argument("--fix-aspect-ratio", action="store_true", help="hold fx = fy (square pixels, as most cameras)")


def _run(args: argparse.Namespace) -> int:
    from dak.workflows.measuring import calibrate_to_file

    calibration = calibrate_to_file(
        args.boards, args.inner_corners, args.square_mm, args.output, args.fix_principal_point, args.fix_aspect_ratio
    )
    if calibration.skipped:
        why = "; ".join(f"{name} ({reason})" for name, reason in calibration.skipped)
        say("calibrate-camera", f"skipped {len(calibration.skipped)} of {len(args.boards)} views: {why}")
    worst = max(e for _, e in calibration.views)
    say(
        "calibrate-camera",
        f"{len(calibration.views)} views, RMS reprojection error {calibration.lens.rms_px:.3f} px "
        f"(worst view {worst:.3f} px), the boards over {calibration.coverage:.0%} of the frame; wrote {args.output}",
    )
    if warning := calibration.poorly_fixed():
        say("calibrate-camera", f"warning: {warning}")
    return 0


COMMAND = Command(
    "calibrate-camera", "calibrate the lens from photographs of a checkerboard", _EXAMPLE, _arguments, _run
)
