"""``dak report``: the notebook sequence on your data (:mod:`dak.workflows.reporting`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dak.cli.options import Command

_EXAMPLE = """example:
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


def _arguments(parser: argparse.ArgumentParser) -> None:
    """The command's options."""
    parser.add_argument("--angles", type=Path, metavar="ANGLES.csv", help="measured angles (default: Table 2)")
    parser.add_argument("--geometry", type=Path, metavar="GEOMETRY.json", help="geometry (default: the paper's finger)")
    parser.add_argument(
        "--validation",
        type=Path,
        metavar="VALIDATION.csv",
        help="measured markers: pressure_bar, joint, x_mm, y_mm (default: Tables 4-7 with the "
        "paper's angles and geometry, none otherwise)",
    )
    parser.add_argument("--out", type=Path, default=None, metavar="DIR", help="report folder (default: reports/)")
    parser.add_argument("--jobs", type=int, default=1, metavar="N", help="notebooks executed at once (default 1)")
    parser.add_argument(
        "--gripper-base-gap-mm",
        type=float,
        metavar="G",
        help="notebook 07's two fingers G mm apart (default: 100, or the smallest gap at which they do not meet)",
    )
    parser.add_argument(
        "--model",
        type=Path,
        metavar="MODEL.json",
        help="your model fitted on these angles (dak fit), used in place of M2: its orders and branches",
    )


def _run(args: argparse.Namespace) -> int:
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


COMMAND = Command("report", "run the notebook sequence on your data (default: the paper's)", _EXAMPLE, _arguments, _run)
