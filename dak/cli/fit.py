"""``dak fit``: fit the angle polynomials and save a model file (:mod:`dak.workflows.fitting`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from dak.cli.options import Command, say

_EXAMPLE = """example:
  dak fit data/examples/angles_long.csv --geometry data/examples/geometry.json --order auto -o model.json

ANGLES.csv is either long form (pressure_bar, chamber, phi_deg[, trial]) or the wide form of
Table 2 (pressure_bar, phi1_deg .. phiN_deg). Every row is one observation: repeated trials
are all fitted (not averaged first). --order auto chooses each angle's order 1-3 by nested
F-tests. Angles with a branch column (dak measure on a video) are fitted branch by branch,
inflate and deflate, hold rows left out; for them, with 3 or more trials, --order auto chooses
by likelihood-ratio tests of a mixed model with a random intercept per trial instead."""


def _arguments(parser: argparse.ArgumentParser) -> None:
    """The command's options."""
    parser.add_argument("angles", type=Path, metavar="ANGLES.csv", help="measured angles (long or wide form)")
    parser.add_argument(
        "--geometry",
        type=Path,
        required=True,
        metavar="GEOMETRY.json",
        help='{"base_mm": [x, y], "lengths_mm": [l1, ..., lN]}',
    )
    parser.add_argument(
        "--order",
        default="2",
        metavar="K|auto",
        help="polynomial order of every angle (default 2, the paper's M2), or 'auto': each angle's "
        "order by nested F-tests over orders 1-3",
    )
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="MODEL.json", help="model file to write")
    parser.add_argument(
        "--quiet", action="store_true", help="print no summary of the fit (by default one line per angle on stdout)"
    )


def _run(args: argparse.Namespace) -> int:
    from dak.workflows.fitting import fit_summary, fit_to_file

    fitted = fit_to_file(args.angles, args.geometry, args.order, args.output)
    for line in fitted.warnings:
        say("fit", f"warning: {line}")
    model = fitted.model
    if not args.quiet:
        print(fit_summary(model))
    if model.branches:
        each = "; ".join(f"{b} orders {list(model.branch_model(b).orders)}" for b in model.branches)
        say("fit", f"wrote {args.output} ({model.n_chambers} angles, branches: {each})")
        return 0
    say("fit", f"wrote {args.output} ({model.n_chambers} angles, orders {list(model.orders)})")
    return 0


COMMAND = Command("fit", "fit the angle polynomials and save a model file", _EXAMPLE, _arguments, _run)
