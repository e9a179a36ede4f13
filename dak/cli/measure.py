"""``dak measure``: photographs or a video sweep measured into markers and angles (:mod:`dak.workflows.measuring`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from dak.cli.options import Command, marks_shape, say
from dak.core.exceptions import UsageError
from dak.workflows.measuring import LINK_TOLERANCE_MM

_EXAMPLE = """examples:
  dak measure data/examples/photos/IMAGES.csv --geometry data/examples/geometry.json \\
              --frame data/examples/photos/FRAME_checkerboard.json -o markers.csv --angles-out angles.csv
  dak measure data/examples/lens/IMAGES.csv --geometry data/examples/geometry.json \\
              --frame data/examples/lens/FRAME.json --camera data/examples/lens/CAMERA.json -o markers.csv

  dak measure data/examples/sweep/sweep.mp4 --pressure-log data/examples/sweep/LOG.csv --offset-s 0.5 \\
              --geometry data/examples/geometry.json --frame data/examples/sweep/FRAME.json \\
              -o markers.csv --angles-out angles.csv

IMAGES.csv: image, pressure_bar[, trial], image paths relative to the CSV. FRAME.json:
{"reference": {"kind": "markers" | "checkerboard" | "points" | "tag", ...},
 "marker": {"diameter_mm": d, "appearance": "dark" | "bright" | "R,G,B"}, "mirror": false}
(see the docs of dak.vision.frame; a finger without marks, --markers outline, has no "marker"). MARKERS.csv is what dak report --validation reads; ANGLES.csv what
dak fit reads; QUALITY.csv has one row per photograph. --points takes Fiji's Results.csv (X, Y and
Label or Slice) or image, u_px, v_px, in place of detection. A video (.mp4, .mov, ...) with
--pressure-log: frame k is at its time in the video (k / fps at a constant rate) + --offset-s on
the log's clock; every row gets time_s, the
interpolated pressure_bar, its branch (inflate, deflate, hold: the sign of dP/dt) and its trial (the
log's cycle, or the video's name); a frame with a hidden marker is skipped and counted."""


def _arguments(parser: argparse.ArgumentParser) -> None:
    """The command's options."""
    parser.add_argument(
        "images", type=Path, metavar="IMAGES.csv|SWEEP.mp4", help="image, pressure_bar[, trial]; or a video sweep"
    )
    parser.add_argument("--geometry", type=Path, required=True, metavar="GEOMETRY.json")
    parser.add_argument("--frame", type=Path, required=True, metavar="FRAME.json")
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="MARKERS.csv")
    parser.add_argument("--angles-out", type=Path, metavar="ANGLES.csv", help="link angles phi_i, for dak fit")
    parser.add_argument(
        "--detections", type=Path, metavar="DETECTIONS.csv", help="every marker in pixels, f_k, residuals"
    )
    parser.add_argument("--overlay", type=Path, metavar="DIR", help="one PNG per photograph, like Figure 9b-d")
    parser.add_argument("--quality", type=Path, metavar="QUALITY.csv", help="one row per photograph: what was found")
    parser.add_argument(
        "--camera", type=Path, metavar="CAMERA.json", help="remove the lens distortion (dak calibrate-camera)"
    )
    parser.add_argument(
        "--points", type=Path, metavar="CLICKED.csv", help="marker centres clicked by hand, in place of detection"
    )
    parser.add_argument(
        "--pressure-log",
        type=Path,
        metavar="LOG.csv",
        help="a video's pressure log: time_s and pressure_bar (or pressure_<unit>: mbar, kpa, psi, ...)",
    )
    parser.add_argument(
        "--offset-s",
        type=float,
        metavar="T",
        help="frame k is at its time in the video (k / fps at a constant rate) + T on the log's clock (default 0)",
    )
    parser.add_argument("--every-bar", type=float, metavar="STEP", help="keep one frame per pressure step (bar)")
    parser.add_argument(
        "--max-skipped",
        default="5%",
        metavar="SHARE",
        help="fail when more than this share of a video's frames cannot be measured (default 5%%)",
    )
    marks_shape(parser, None)
    parser.add_argument(
        "--markers",
        choices=["beads", "outline", "tags"],
        default="beads",
        help="beads (default): the marks FRAME.json describes; outline: a finger without marks, by its centreline "
        "(dak outline), a joint every link's length along its edge; needs --base and a checkerboard, dots or tag "
        "reference; tags: every printed tag but the reference tag, its position and angle (-o TAGS.csv)",
    )
    parser.add_argument("--base", metavar="U,V", help="with --markers outline: where the finger leaves its clamp")
    parser.add_argument(
        "--toward",
        type=float,
        metavar="DEG",
        help="with --markers outline: the direction it leaves in (see dak outline)",
    )
    parser.add_argument(
        "--appearance",
        metavar="bright|dark|R,G,B|pick:U,V",
        help="with --markers outline: the finger's look (default: FRAME.json's marker appearance)",
    )
    parser.add_argument(
        "--link-tolerance-mm",
        type=float,
        default=LINK_TOLERANCE_MM,
        metavar="T",
        help=f"refuse a photograph whose measured link lengths differ from the geometry by more ({LINK_TOLERANCE_MM:g} mm)",
    )


def _outline_options(args: argparse.Namespace):
    """``--markers outline``'s options as :class:`dak.workflows.measuring.OutlineOptions`, or None for beads."""
    from dak.workflows.measuring import OutlineOptions

    given = [name for name in ("base", "toward", "appearance") if getattr(args, name) is not None]
    if args.markers != "outline":
        if given:
            raise UsageError(f"--{given[0]} applies to --markers outline only")
        return None
    if args.base is None:
        raise UsageError("--markers outline needs --base U,V: where the finger leaves its clamp")
    return OutlineOptions(args.base, args.toward, args.appearance)


def _measure_tags(args: argparse.Namespace) -> int:
    from dak.workflows.measuring import tags_to_file

    for option in ("angles_out", "detections", "quality", "overlay", "points", "pressure_log", "base", "shape"):
        if getattr(args, option, None) is not None:
            raise UsageError(
                f"--{option.replace('_', '-')} does not apply to --markers tags, which writes the tags' table alone"
            )
    table = tags_to_file(args.images, args.frame, args.output, args.camera)
    say("measure", f"{table['image'].nunique()} photographs, {len(table)} tags, wrote {args.output}")
    return 0


def _run(args: argparse.Namespace) -> int:
    from dak.workflows.measuring import measure_to_files

    if args.markers == "tags":
        return _measure_tags(args)

    measured = measure_to_files(
        args.images, args.geometry, args.frame, args.output,
        angles_out=args.angles_out, detections_out=args.detections, quality_out=args.quality, overlay_dir=args.overlay,
        camera_path=args.camera, points_path=args.points, link_tolerance_mm=args.link_tolerance_mm,
        pressure_log=args.pressure_log, offset_s=args.offset_s, every_bar=args.every_bar, max_skipped=args.max_skipped,
        shape=args.shape, outline=_outline_options(args),
    )  # fmt: skip
    written = [str(p) for p in (args.output, args.angles_out, args.detections, args.quality) if p is not None]
    if args.overlay is not None and getattr(measured, "overlays", None):
        written.append(f"{len(measured.overlays)} overlays in {args.overlay}")
    from dak.workflows.measuring import MeasuredPhotographs

    if isinstance(measured, MeasuredPhotographs):
        say("measure", f"{len(measured.shots)} photographs, wrote {', '.join(written)}")
    else:
        kept = int(measured.quality["status"].eq("measured").sum())
        say(
            "measure",
            f"{measured.n_frames} frames, {len(measured.skipped)} skipped, {kept} written; wrote {', '.join(written)}",
        )
    return 0


COMMAND = Command(
    "measure", "measure the markers in photographs (Figure 9) into markers and angles", _EXAMPLE, _arguments, _run
)
