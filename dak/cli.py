"""Command-line interface: ``dak fit``, ``dak shape``, ``dak detect``, ``dak measure``, ``dak calibrate-camera``, ``dak export`` and ``dak report`` (also ``python -m dak``).

The command line parses arguments and prints lines; the work is done by :mod:`dak.workflows`.

Every malformed input ends with one line on standard error naming the file and,
where it applies, the row and column, a non-zero exit code, no traceback and no
output file left behind.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from dak.core.exceptions import DataError, OpeningError, ReportError, UsageError
from dak.workflows import PRESSURE_UNITS, error_line
from dak.workflows.measuring import LINK_TOLERANCE_MM

EXIT_BAD_INPUT = 2
EXIT_FAILURE = 1

FIT_EXAMPLE = """example:
  dak fit data/examples/angles_long.csv --geometry data/examples/geometry.json --order auto -o model.json

ANGLES.csv is either long form (pressure_bar, chamber, phi_deg[, trial]) or the wide form of
Table 2 (pressure_bar, phi1_deg .. phiN_deg). Every row is one observation: repeated trials
are all fitted (not averaged first). --order auto chooses each angle's order 1-3 by nested
F-tests. Angles with a branch column (dak measure on a video) are fitted branch by branch,
inflate and deflate, hold rows left out; for them, with 3 or more trials, --order auto chooses
by likelihood-ratio tests of a mixed model with a random intercept per trial instead."""

SHAPE_EXAMPLE = """example:
  dak shape model.json --pressure 0.3 0.6 0.9

prints CSV: pressure_bar, joint, x_mm, y_mm, phi_deg, q_deg (joint 0 is A0, which has no link
angle). A pressure outside the calibrated range is refused unless --extrapolate is given.
A model fitted on a video sweep has two branches: --branch deflate for the way down (the
inflation's is the default, as the model file says); the output then has a branch column."""

REPORT_EXAMPLE = """example:
  dak report --angles data/examples/angles_long.csv --geometry data/examples/geometry.json \\
             --validation data/examples/validation.csv --out my_report

runs the notebook sequence on these data and writes my_report/tables, my_report/figures,
my_report/html and my_report/index.html, printing one line per notebook with its time.
Without arguments it is `make report`: the paper's data into reports/. When the files are
the paper's own (recognised by their checksums), the report compares with the paper too.
A notebook that fails does not stop the others: every report is written, and the command then
exits with 1 naming the failed notebook. `python -m dak report` is the same command.
With --model MODEL.json (what `dak fit ... --order auto` wrote on the same angles) the report uses
that model, its orders and branches, wherever it uses one model; the paper's M1-M2 comparison stays."""


MEASURE_EXAMPLE = """examples:
  dak measure data/examples/photos/IMAGES.csv --geometry data/examples/geometry.json \\
              --frame data/examples/photos/FRAME_checkerboard.json -o markers.csv --angles-out angles.csv
  dak measure data/examples/lens/IMAGES.csv --geometry data/examples/geometry.json \\
              --frame data/examples/lens/FRAME.json --camera data/examples/lens/CAMERA.json -o markers.csv

  dak measure data/examples/sweep/sweep.mp4 --pressure-log data/examples/sweep/LOG.csv --offset-s 0.5 \\
              --geometry data/examples/geometry.json --frame data/examples/sweep/FRAME.json \\
              -o markers.csv --angles-out angles.csv

IMAGES.csv: image, pressure_bar[, trial], image paths relative to the CSV. FRAME.json:
{"reference": {"kind": "markers" | "checkerboard" | "points", ...},
 "marker": {"diameter_mm": d, "appearance": "dark" | "bright" | "R,G,B"}, "mirror": false}
(see the docs of dak.vision.frame). MARKERS.csv is what dak report --validation reads; ANGLES.csv what
dak fit reads; QUALITY.csv has one row per photograph. --points takes Fiji's Results.csv (X, Y and
Label or Slice) or image, u_px, v_px, in place of detection. A video (.mp4, .mov, ...) with
--pressure-log: frame k is at its time in the video (k / fps at a constant rate) + --offset-s on
the log's clock; every row gets time_s, the
interpolated pressure_bar, its branch (inflate, deflate, hold: the sign of dP/dt) and its trial (the
log's cycle, or the video's name); a frame with a hidden marker is skipped and counted."""

OUTLINE_EXAMPLE = """example:
  dak outline photos/*.jpg --appearance bright --base 570,285 --toward -90 -o centreline.csv --overlay overlays/

writes each photograph's centreline from the base to the tip, every pixel of arc (image, s_px, u_px, v_px,
tangent_deg, width_px): the line midway between the finger's two edges, its direction counter-clockwise from +u
as seen (v up), in the same pixels as dak detect's. For one video: frame, time_s in place of image. The finger is
the region of its look (--appearance bright, dark, R,G,B or pick:U,V) that leaves its clamp at --base."""

DETECT_EXAMPLE = """example:
  dak detect data/examples/photos/*.jpg --appearance 220,40,40 -o detections.csv --overlay overlays/

writes every marker found in each photograph (image, u_px, v_px, radius_px, score), not yet named;
the pixel (0, 0) is the centre of the top-left pixel. For one video (.mp4, .mov, ...): frame, time_s,
u_px, v_px, radius_px, score, the markers followed from frame to frame. --appearance is dark, bright, a rough colour
R,G,B (0-255) or pick:U,V (a pixel on one mark), from which the marks' colour is learned in the photograph (a video:
its first frame); --diameter-px a rough guess of the markers' size (+-30 %), found by itself without it; --count N
how many marks there are."""

CALIBRATE_EXAMPLE = """example:
  dak calibrate-camera data/examples/lens/board_*.jpg --inner-corners 9x6 --square-mm 10 -o CAMERA.json

calibrates the lens (OpenCV's pinhole model with radial and tangential distortion) from 10 or so
photographs of a flat checkerboard in different positions and tilts, all of one size, taken with the
camera and zoom of the measurement; prints the RMS reprojection error. --inner-corners counts the
corners where four squares meet (a board of 10 x 7 squares has 9 x 6)."""

EXPORT_EXAMPLE = """example:
  dak export model.json --lang c -o dak_model.h --gripper-base-gap-mm 100

writes one C99 header (math.h and stdint.h only) with dak_angles, dak_relative_angles and
dak_shape, and with a gripper mount dak_opening and dak_pressure_for_opening; define DAK_REAL
as float before including it for single precision. See examples/controller/."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit code 2, as argparse does, without usage noise
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _say(command: str, text: str) -> None:
    """One line of ``dak COMMAND`` on standard error: what it wrote, a warning, a note."""
    print(f"dak {command}: {text}", file=sys.stderr)


def _pictures(parser: argparse.ArgumentParser) -> None:
    """The pictures a command reads: photographs, or one video (``dak detect``, ``dak outline``)."""
    parser.add_argument(
        "images", type=Path, nargs="+", metavar="IMAGE", help="photographs (PNG, JPEG, TIFF), or one video"
    )


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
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
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def command(name: str, summary: str, example: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=summary, epilog=example, formatter_class=argparse.RawDescriptionHelpFormatter)

    fit = command("fit", "fit the angle polynomials and save a model file", FIT_EXAMPLE)
    fit.add_argument("angles", type=Path, metavar="ANGLES.csv", help="measured angles (long or wide form)")
    fit.add_argument(
        "--geometry",
        type=Path,
        required=True,
        metavar="GEOMETRY.json",
        help='{"base_mm": [x, y], "lengths_mm": [l1, ..., lN]}',
    )
    fit.add_argument(
        "--order",
        default="2",
        metavar="K|auto",
        help="polynomial order of every angle (default 2, the paper's M2), or 'auto': each angle's "
        "order by nested F-tests over orders 1-3",
    )
    fit.add_argument("-o", "--output", type=Path, required=True, metavar="MODEL.json", help="model file to write")
    fit.add_argument(
        "--quiet", action="store_true", help="print no summary of the fit (by default one line per angle on stdout)"
    )

    shape = command("shape", "print joint positions and angles as CSV", SHAPE_EXAMPLE)
    shape.add_argument("model", type=Path, metavar="MODEL.json")
    given = shape.add_mutually_exclusive_group(required=True)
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
    shape.add_argument("--extrapolate", action="store_true", help="allow pressures outside the calibrated range")
    shape.add_argument(
        "-o",
        "--output",
        type=Path,
        metavar="SHAPE.csv",
        help="write the table to this file (nothing is written when the command refuses; `> file` would leave it empty)",
    )
    shape.add_argument(
        "--branch",
        metavar="inflate|deflate",
        help="the branch of a model fitted on a video sweep (default: the model file's, the inflation's)",
    )

    measure = command(
        "measure", "measure the markers in photographs (Figure 9) into markers and angles", MEASURE_EXAMPLE
    )
    measure.add_argument(
        "images", type=Path, metavar="IMAGES.csv|SWEEP.mp4", help="image, pressure_bar[, trial]; or a video sweep"
    )
    measure.add_argument("--geometry", type=Path, required=True, metavar="GEOMETRY.json")
    measure.add_argument("--frame", type=Path, required=True, metavar="FRAME.json")
    measure.add_argument("-o", "--output", type=Path, required=True, metavar="MARKERS.csv")
    measure.add_argument("--angles-out", type=Path, metavar="ANGLES.csv", help="link angles phi_i, for dak fit")
    measure.add_argument(
        "--detections", type=Path, metavar="DETECTIONS.csv", help="every marker in pixels, f_k, residuals"
    )
    measure.add_argument("--overlay", type=Path, metavar="DIR", help="one PNG per photograph, like Figure 9b-d")
    measure.add_argument("--quality", type=Path, metavar="QUALITY.csv", help="one row per photograph: what was found")
    measure.add_argument(
        "--camera", type=Path, metavar="CAMERA.json", help="remove the lens distortion (dak calibrate-camera)"
    )
    measure.add_argument(
        "--points", type=Path, metavar="CLICKED.csv", help="marker centres clicked by hand, in place of detection"
    )
    measure.add_argument(
        "--pressure-log",
        type=Path,
        metavar="LOG.csv",
        help="a video's pressure log: time_s and pressure_bar (or pressure_<unit>: mbar, kpa, psi, ...)",
    )
    measure.add_argument(
        "--offset-s",
        type=float,
        metavar="T",
        help="frame k is at its time in the video (k / fps at a constant rate) + T on the log's clock (default 0)",
    )
    measure.add_argument("--every-bar", type=float, metavar="STEP", help="keep one frame per pressure step (bar)")
    measure.add_argument(
        "--max-skipped",
        default="5%",
        metavar="SHARE",
        help="fail when more than this share of a video's frames cannot be measured (default 5%%)",
    )
    measure.add_argument(
        "--shape",
        choices=["round", "any"],
        help="round: discs and beads, centred on their outline; any: tape bands, painted dots, stickers, at their "
        "centroid (default: the frame file's marker.shape, round)",
    )
    measure.add_argument(
        "--markers",
        choices=["beads", "outline", "tags"],
        default="beads",
        help="beads (default): the marks FRAME.json describes; outline: a finger without marks, by its centreline "
        "(dak outline), a joint every link's length along its edge; needs --base and a checkerboard, dots or tag "
        "reference; tags: every printed tag but the reference tag, its position and angle (-o TAGS.csv)",
    )
    measure.add_argument("--base", metavar="U,V", help="with --markers outline: where the finger leaves its clamp")
    measure.add_argument(
        "--toward",
        type=float,
        metavar="DEG",
        help="with --markers outline: the direction it leaves in (see dak outline)",
    )
    measure.add_argument(
        "--appearance",
        metavar="bright|dark|R,G,B|pick:U,V",
        help="with --markers outline: the finger's look (default: FRAME.json's marker appearance)",
    )
    measure.add_argument(
        "--link-tolerance-mm",
        type=float,
        default=LINK_TOLERANCE_MM,
        metavar="T",
        help=f"refuse a photograph whose measured link lengths differ from the geometry by more ({LINK_TOLERANCE_MM:g} mm)",
    )

    det = command("detect", "find the markers in photographs, without naming them", DETECT_EXAMPLE)
    _pictures(det)
    det.add_argument(
        "--appearance",
        required=True,
        metavar="dark|bright|R,G,B|pick:U,V|aruco",
        help="the markers' look: darker or brighter than around them, a rough colour (0-255), or a pixel on one "
        "mark (the colour is learned from the photograph from there); aruco: printed ArUco or AprilTag 36h11 tags "
        "(aruco:4X4_50 names the dictionary), written with their id and rotation angle_deg",
    )
    det.add_argument("--diameter-px", type=float, metavar="D", help="a rough guess of their diameter in pixels")
    det.add_argument(
        "--count",
        type=int,
        metavar="N",
        help="how many marks there are: the N most mark-like are kept (sizes may differ up to 2.5 times), and a "
        "line says where fewer stand out",
    )
    det.add_argument(
        "--shape",
        choices=["round", "any"],
        default="round",
        help="round (default): discs and beads, centred on their outline; any: tape bands, painted dots, stickers, "
        "at their centroid",
    )
    det.add_argument("-o", "--output", type=Path, required=True, metavar="DETECTIONS.csv")
    det.add_argument(
        "--overlay",
        type=Path,
        metavar="DIR",
        help="one PNG per photograph with the detections; a video: one, its marks' paths",
    )

    out = command("outline", "measure a finger without marks: its centreline from the base to the tip", OUTLINE_EXAMPLE)
    _pictures(out)
    out.add_argument(
        "--appearance",
        required=True,
        metavar="bright|dark|R,G,B|pick:U,V",
        help="the finger's look: brighter or darker than the background, its colour (0-255), or a pixel on it",
    )
    out.add_argument(
        "--base",
        required=True,
        metavar="U,V",
        help="where the finger leaves its clamp: a pixel at the clamp's edge, on the finger",
    )
    out.add_argument(
        "--toward",
        type=float,
        metavar="DEG",
        help="the direction it leaves in, counter-clockwise from +u as seen (v up): 90 up, -90 down; found by itself "
        "without it (give it for a finger clamped at its middle, one half each call)",
    )
    out.add_argument("-o", "--output", type=Path, required=True, metavar="CENTRELINE.csv")
    out.add_argument(
        "--overlay", type=Path, metavar="DIR", help="one PNG per photograph: the region and the centreline"
    )

    cal = command("calibrate-camera", "calibrate the lens from photographs of a checkerboard", CALIBRATE_EXAMPLE)
    cal.add_argument("boards", type=Path, nargs="+", metavar="BOARD_IMAGE", help="photographs of the board")
    cal.add_argument("--inner-corners", required=True, metavar="COLSxROWS", help="e.g. 9x6")
    cal.add_argument("--square-mm", type=float, required=True, metavar="S", help="a square's side in mm")
    cal.add_argument("-o", "--output", type=Path, required=True, metavar="CAMERA.json")
    cal.add_argument(
        "--fix-principal-point",
        action="store_true",
        help="hold the principal point at the frame's centre (when the views cannot fix it: boards near the centre)",
    )
    cal.add_argument("--fix-aspect-ratio", action="store_true", help="hold fx = fy (square pixels, as most cameras)")

    export = command("export", "write the model as a dependency-free C99 header for a controller", EXPORT_EXAMPLE)
    export.add_argument("model", type=Path, metavar="MODEL.json")
    export.add_argument("--lang", required=True, choices=["c"], help="the language of the export (c: one C99 header)")
    export.add_argument("-o", "--output", type=Path, required=True, metavar="HEADER.h", help="file to write")
    export.add_argument(
        "--gripper-base-gap-mm",
        type=float,
        metavar="G",
        help="also export the opening of two opposed fingers with bases G mm apart (as dak.Gripper)",
    )
    export.add_argument(
        "--pad-thickness-mm",
        type=float,
        default=0.0,
        metavar="T",
        help="gripping pads T mm thick on the bending side (default 0)",
    )
    export.add_argument("--prefix", default="dak", help="prefix of the C names (default dak: dak_shape, DAK_N_LINKS)")

    report = command("report", "run the notebook sequence on your data (default: the paper's)", REPORT_EXAMPLE)
    report.add_argument("--angles", type=Path, metavar="ANGLES.csv", help="measured angles (default: Table 2)")
    report.add_argument("--geometry", type=Path, metavar="GEOMETRY.json", help="geometry (default: the paper's finger)")
    report.add_argument(
        "--validation",
        type=Path,
        metavar="VALIDATION.csv",
        help="measured markers: pressure_bar, joint, x_mm, y_mm (default: Tables 4-7 with the "
        "paper's angles and geometry, none otherwise)",
    )
    report.add_argument("--out", type=Path, default=None, metavar="DIR", help="report folder (default: reports/)")
    report.add_argument("--jobs", type=int, default=1, metavar="N", help="notebooks executed at once (default 1)")
    report.add_argument(
        "--gripper-base-gap-mm",
        type=float,
        metavar="G",
        help="notebook 07's two fingers G mm apart (default: 100, or the smallest gap at which they do not meet)",
    )
    report.add_argument(
        "--model",
        type=Path,
        metavar="MODEL.json",
        help="your model fitted on these angles (dak fit), used in place of M2: its orders and branches",
    )
    return parser


def _version() -> str:
    from dak import __version__

    return f"dak {__version__}"


def _fit(args: argparse.Namespace) -> int:
    from dak.workflows.fitting import fit_summary, fit_to_file

    fitted = fit_to_file(args.angles, args.geometry, args.order, args.output)
    for line in fitted.warnings:
        _say("fit", f"warning: {line}")
    model = fitted.model
    if not args.quiet:
        print(fit_summary(model))
    if model.branches:
        each = "; ".join(f"{b} orders {list(model.branch_model(b).orders)}" for b in model.branches)
        _say("fit", f"wrote {args.output} ({model.n_chambers} angles, branches: {each})")
        return 0
    _say("fit", f"wrote {args.output} ({model.n_chambers} angles, orders {list(model.orders)})")
    return 0


def _shape(args: argparse.Namespace) -> int:
    from dak.workflows.shaping import shape_from_file

    unit, texts = next(
        (key, getattr(args, "pressure" if key == "bar" else f"pressure_{key}"))
        for key in PRESSURE_UNITS
        if getattr(args, "pressure" if key == "bar" else f"pressure_{key}") is not None
    )
    shaped = shape_from_file(args.model, texts, unit, args.extrapolate, args.branch, output=args.output)
    if shaped.branches and args.branch is None:
        others = ", ".join(b for b in shaped.branches if b != shaped.branch)
        _say("shape", f"the model has branches; using {shaped.branch}, its default (--branch {others} for the other)")
    if shaped.extrapolated:
        _say("shape", f"warning: {shaped.extrapolated} is outside the calibrated range; extrapolating")
    if args.output is None:
        sys.stdout.write(shaped.csv)
    else:
        _say("shape", f"wrote {args.output}")
    return 0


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
    _say("measure", f"{table['image'].nunique()} photographs, {len(table)} tags, wrote {args.output}")
    return 0


def _measure(args: argparse.Namespace) -> int:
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
        _say("measure", f"{len(measured.shots)} photographs, wrote {', '.join(written)}")
    else:
        kept = int(measured.quality["status"].eq("measured").sum())
        _say(
            "measure",
            f"{measured.n_frames} frames, {len(measured.skipped)} skipped, {kept} written; wrote {', '.join(written)}",
        )
    return 0


def _detect(args: argparse.Namespace) -> int:
    from dak.workflows.measuring import detect_to_files

    found = detect_to_files(
        args.images, args.appearance, args.output, args.diameter_px, args.overlay, args.shape, args.count
    )
    for note in found.notes:
        _say("detect", note)
    what = "tags" if "id" in found.table.columns else "markers"
    if "frame" in found.table.columns:
        frames = found.table["frame"].nunique()
        _say("detect", f"{len(found.table)} {what} in {frames} frames; wrote {args.output}")
        return 0
    counts = found.table.groupby("image", sort=False).size()
    each = ", ".join(f"{counts.get(Path(p).name, 0)}" for p in args.images)
    _say("detect", f"{len(args.images)} photographs, {what} found: {each}; wrote {args.output}")
    return 0


def _outline(args: argparse.Namespace) -> int:
    from dak.workflows.outlining import outline_to_files

    found = outline_to_files(args.images, args.appearance, args.base, args.output, args.toward, args.overlay)
    table = found.table
    if "frame" in table.columns:
        lengths = table.groupby("frame")["s_px"].max()
        _say(
            "outline",
            f"{len(lengths)} frames, centrelines {lengths.min():.0f}-{lengths.max():.0f} px; wrote {args.output}",
        )
        return 0
    lengths = table.groupby("image", sort=False)["s_px"].max()
    each = ", ".join(f"{lengths.get(Path(p).name, 0):.0f}" for p in args.images)
    _say("outline", f"{len(args.images)} photographs, centrelines (px): {each}; wrote {args.output}")
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    from dak.workflows.measuring import calibrate_to_file

    calibration = calibrate_to_file(
        args.boards, args.inner_corners, args.square_mm, args.output, args.fix_principal_point, args.fix_aspect_ratio
    )
    if calibration.skipped:
        why = "; ".join(f"{name} ({reason})" for name, reason in calibration.skipped)
        _say("calibrate-camera", f"skipped {len(calibration.skipped)} of {len(args.boards)} views: {why}")
    worst = max(e for _, e in calibration.views)
    _say(
        "calibrate-camera",
        f"{len(calibration.views)} views, RMS reprojection error {calibration.lens.rms_px:.3f} px "
        f"(worst view {worst:.3f} px), the boards over {calibration.coverage:.0%} of the frame; wrote {args.output}",
    )
    if warning := calibration.poorly_fixed():
        _say("calibrate-camera", f"warning: {warning}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from dak.workflows.exporting import export_file

    export_file(args.model, args.output, args.lang, args.gripper_base_gap_mm, args.pad_thickness_mm, args.prefix)
    if args.gripper_base_gap_mm is None:
        _say("export", f"wrote {args.output}: the shape only, no gripper (examples/controller/shape_loop.c fits it)")
    else:
        _say("export", f"wrote {args.output}: the shape and the gripper (examples/controller/controller.c fits it)")
    return 0


def _report(args: argparse.Namespace) -> int:
    from dak.workflows.reporting import report_files

    report_files(
        args.angles,
        args.geometry,
        args.validation,
        args.out,
        args.jobs,
        log=lambda line: print(line, file=sys.stderr),
        gripper_base_gap_mm=args.gripper_base_gap_mm,
        model_path=args.model,
    )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``dak`` and ``python -m dak``; returns the exit code."""
    args = _parser().parse_args(argv)
    handler = {
        "fit": _fit,
        "shape": _shape,
        "measure": _measure,
        "detect": _detect,
        "outline": _outline,
        "calibrate-camera": _calibrate,
        "export": _export,
        "report": _report,
    }[args.command]
    try:
        return handler(args)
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
