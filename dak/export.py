"""Exporting a fitted model to where the gripper is controlled: one dependency-free C99 header.

:func:`export_c` writes a header that includes only ``<math.h>`` and ``<stdint.h>``: no
allocation, no stdio, no recursion, no state beyond constants. It evaluates the same formulas
as the model's kernel (``dak.core.kernel``) in the same order (Horner's scheme on the padded coefficients, Eq. 6
summed link by link), so in double precision it agrees with ``model.shape`` to rounding. The
real type is ``DAK_REAL`` (``double``; ``float`` when defined first, for microcontrollers
without a double-precision FPU).

With a gripper mount it also writes the opening of two opposed fingers (:class:`dak.gripper.Gripper`
with :func:`dak.gripper.opposed_pair`) and its inverse, a bracketed Newton iteration started from a
table of the inverse, with a fixed maximum number of iterations, that never leaves the calibrated range.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from dak import __version__
from dak.core._files import atomic_write
from dak.core.exceptions import OpeningError, UsageError
from dak.core.model import DAKModel
from dak.core.modelfile import SCHEMA, SCHEMA_VERSION
from dak.gripper import Gripper

#: points of the inverse-opening table the header carries (a start for Newton's method)
INVERSE_TABLE_SIZE = 65
LANGUAGES = ("c",)


def _c(value: float) -> str:
    """A double literal that round-trips exactly (``%.17g``), always with a decimal point or exponent."""
    text = f"{float(value):.17g}"
    return text if re.search(r"[.eEn]", text) else text + ".0"


def _array(values) -> str:
    return "{" + ", ".join(_c(v) for v in np.ravel(values)) + "}"


def export_c(
    model: DAKModel,
    path: str | Path,
    gripper_base_gap_mm: float | None = None,
    pad_thickness_mm: float = 0.0,
    prefix: str = "dak",
    model_file: str | Path | None = None,
    command: str | None = None,
) -> Path:
    """Write ``model`` as a self-contained C99 header.

    Parameters
    ----------
    model
        A fitted or loaded :class:`~dak.core.model.DAKModel`.
    path
        The header to write (atomically: nothing is left on error).
    gripper_base_gap_mm, pad_thickness_mm
        A mount of two opposed fingers, as :class:`dak.gripper.Gripper` takes them; with a base gap
        the header also has ``<prefix>_opening`` and ``<prefix>_pressure_for_opening``.
    prefix
        Prefix of every function (``dak_shape``) and, in capitals, of every macro (``DAK_N_LINKS``).
    model_file
        The model file the model came from, named with its SHA-256 in the header's comment.
    command
        The command that made the header, for the comment.

    Returns
    -------
    Path

    Raises
    ------
    UsageError
        On a prefix that is not a C identifier or a negative pad thickness.
    OpeningError
        If the fingers meet or cross on the mount: their opening is not monotone over the calibrated range,
        so an opening does not fix one pressure (the message gives the smallest base gap that works).
    """
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", prefix):
        raise UsageError(f"prefix {prefix!r} is not a C identifier")
    text = c_header(model, gripper_base_gap_mm, pad_thickness_mm, prefix, model_file, command, Path(path).name)
    with atomic_write(path) as stream:
        stream.write(text)
    return Path(path)


def c_header(
    model: DAKModel,
    gripper_base_gap_mm: float | None = None,
    pad_thickness_mm: float = 0.0,
    prefix: str = "dak",
    model_file: str | Path | None = None,
    command: str | None = None,
    header_name: str = "dak_model.h",
) -> str:
    """The text of the header :func:`export_c` writes.

    A model with two branches (fitted on a video sweep) gets each branch's functions under its own
    name (``dak_inflate_shape``, ``dak_deflate_shape``) and the public ones with a branch argument:
    ``dak_shape(p, DAK_BRANCH_DEFLATE, x, y)``, ``dak_pressure_for_opening(w, DAK_BRANCH_DEFLATE, &p)``.
    """
    from dak.core._files import file_sha256

    P, M = prefix, prefix.upper()
    guard = re.sub(r"\W", "_", header_name).upper()
    if model_file is not None:
        origin = f"{Path(model_file).name} (sha256 {file_sha256(model_file)}), schema {SCHEMA} version {SCHEMA_VERSION}"
    else:
        origin = f"a model in memory, schema {SCHEMA} version {SCHEMA_VERSION}"
    branches = model.branches
    if branches:
        ranges = "; ".join(
            f"{b} {model.branch_model(b).pressure_range_bar[0]:g} to {model.branch_model(b).pressure_range_bar[1]:g} bar"
            for b in branches
        )
        branch_note = (
            "\n * Two branches (hysteresis): every public function takes the branch after its first argument,\n"
            f" * {' or '.join(f'{M}_BRANCH_{b.upper()}' for b in branches)}; another returns -2 (outputs untouched)."
        )
    else:
        low, high = model.pressure_range_bar
        ranges, branch_note = f"{low:g} to {high:g} bar", ""
    parts = [_PREAMBLE.format(
        header_name=header_name, version=__version__, origin=origin, ranges=ranges,
        command=command or "dak.export.export_c", M=M, guard=guard, branch_note=branch_note,
    )]  # fmt: skip
    if not branches:
        parts.append(_curve_part(model, P, M, M))
        if gripper_base_gap_mm is not None:
            parts.append(_gripper_part(model, float(gripper_base_gap_mm), float(pad_thickness_mm), P, M, M))
    else:
        for b in branches:
            sub, Pb, Mb = model.branch_model(b), f"{P}_{b}", f"{M}_{b.upper()}"
            parts.append(f"\n/* ==== the {b} branch ==== */\n")
            parts.append(_curve_part(sub, Pb, Mb, M))
            if gripper_base_gap_mm is not None:
                parts.append(_gripper_part(sub, float(gripper_base_gap_mm), float(pad_thickness_mm), Pb, Mb, M))
        parts.append(_dispatch(model, P, M, gripper_base_gap_mm is not None))
    parts.append(f"\n#endif /* {guard} */\n")
    return "".join(parts)


_PREAMBLE = """/* {header_name}: a DAK model exported by dak {version} (Actuators 2022, 11(2), 58).
 *
 * model file:        {origin}
 * calibrated range:  {ranges}
 * made by:           {command}
 *
 * phi_j(P) = sum_k b_kj P^k (Eq. 4/5, deg, bar); joints A_0..A_N by Eq. 6, link j at phi_j (mm).
 * Every function returns 0 inside the calibrated range, 1 outside it (still evaluated), -1 for NaN
 * (outputs untouched).{branch_note} Define {M}_REAL as float before including this header for single precision.
 * Includes <math.h> and <stdint.h> only; no allocation, no I/O, no recursion, no state but constants.
 */
#ifndef {guard}
#define {guard}

#include <math.h>
#include <stdint.h>

#ifndef {M}_REAL
#define {M}_REAL double
#endif
#define {M}_PASTE2_(a, b) a##b
#define {M}_PASTE_(a, b) {M}_PASTE2_(a, b)
#define {M}_IS_FLOAT_float 1
#if {M}_PASTE_({M}_IS_FLOAT_, {M}_REAL)
#define {M}_SIN_ sinf
#define {M}_COS_ cosf
#define {M}_SQRT_ sqrtf
#define {M}_FABS_ fabsf
#define {M}_P_TOL_BAR_ (({M}_REAL)1e-6)
#else
#define {M}_SIN_ sin
#define {M}_COS_ cos
#define {M}_SQRT_ sqrt
#define {M}_FABS_ fabs
#define {M}_P_TOL_BAR_ (({M}_REAL)1e-13)
#endif

"""


def _curve_part(model: DAKModel, P: str, M: str, R: str) -> str:
    """One curve set's constants and functions: names prefixed ``P``/``M``, the real type and maths ``R``'s."""
    n, width = model.n_chambers, model.coefficient_array.shape[1]
    low, high = model.pressure_range_bar
    rows = ",\n    ".join(_array(model.coefficient_array[j, ::-1]) for j in range(n))
    return _template("curves.h").substitute(
        M=M, P=P, R=R, n_links=n, order=width - 1, p_min=_c(low), p_max=_c(high), rows=rows,
        lengths=_array(model.kernel.lengths), base=_array(model.kernel.base),
    )  # fmt: skip


#: the public functions of a header with branches, each dispatching on its branch argument
_DISPATCHED = (
    (
        "angles",
        "{R}_REAL pressure_bar, int branch, {R}_REAL phi_deg[{M}_N_LINKS]",
        "pressure_bar, phi_deg",
        "Eq. 4/5: absolute angles phi_1..phi_N (deg) on a branch",
    ),
    (
        "relative_angles",
        "{R}_REAL pressure_bar, int branch, {R}_REAL q_deg[{M}_N_LINKS]",
        "pressure_bar, q_deg",
        "Eq. 7: relative angles (deg) on a branch",
    ),
    (
        "shape",
        "{R}_REAL pressure_bar, int branch, {R}_REAL x_mm[{M}_N_LINKS + 1], {R}_REAL y_mm[{M}_N_LINKS + 1]",
        "pressure_bar, x_mm, y_mm",
        "Eq. 6: joints A_0..A_N (mm) on a branch",
    ),
)
_DISPATCHED_GRIPPER = (
    (
        "opening",
        "{R}_REAL pressure_bar, int branch, {R}_REAL *tip_gap_mm",
        "pressure_bar, tip_gap_mm",
        "the gripper's opening (mm) on a branch",
    ),
    (
        "pressure_for_opening",
        "{R}_REAL opening_mm, int branch, {R}_REAL *pressure_bar",
        "opening_mm, pressure_bar",
        "the pressure (bar) at which the opening is opening_mm on a branch: the deflation's when deflating",
    ),
)


def _dispatch(model: DAKModel, P: str, M: str, gripper: bool) -> str:
    """The public functions of a header with branches: the branch's constant picks its functions."""
    lines = ["\n/* ==== the public functions: the branch picks the curves ==== */"]
    for k, b in enumerate(model.branches):
        lines.append(f"#define {M}_BRANCH_{b.upper()} {k}")
    lines.append(f"#define {M}_N_LINKS {model.n_chambers}")
    for name, signature, arguments, doc in _DISPATCHED + (_DISPATCHED_GRIPPER if gripper else ()):
        cases = "\n".join(
            f"    case {M}_BRANCH_{b.upper()}: return {P}_{b}_{name}({arguments});" for b in model.branches
        )
        lines.append(
            f"""
/* {doc} */
static inline int {P}_{name}({signature.format(R=M, M=M)})
{{{{
    switch (branch) {{{{
{cases}
    default: return -2;
    }}}}
}}}}""".replace("{{", "{").replace("}}", "}")
        )
    return "\n".join(lines) + "\n"


def _template(name: str):
    """A part of the header, ``dak/templates/c/<name>``, as a :class:`string.Template` (``${M}``: the macros'
    prefix, ``${P}`` the functions', ``${R}`` the real type's): C written as C, not inside Python strings."""
    from importlib import resources
    from string import Template

    return Template((resources.files("dak") / "templates" / "c" / name).read_text(encoding="utf-8"))


def _gripper_part(model: DAKModel, base_gap_mm: float, pad_thickness_mm: float, P: str, M: str, R: str) -> str:
    """The opening of two opposed fingers and its inverse, with the constants of :class:`dak.gripper.Gripper`."""
    if not base_gap_mm > 0:
        raise UsageError(f"gripper_base_gap_mm must be positive, not {base_gap_mm:g}")
    gripper = Gripper(model, base_gap_mm=base_gap_mm, pad_thickness_mm=pad_thickness_mm)
    try:
        lo_w, hi_w = gripper.reachable_range_mm("tip")
    except OpeningError as exc:
        raise OpeningError(f"gripper_base_gap_mm {base_gap_mm:g}: {exc}") from None
    w_sorted, p_sorted, dpdw = gripper.inverse_table("tip")  # the inverse the Python path starts from
    pick = np.unique(np.round(np.linspace(0, len(w_sorted) - 1, INVERSE_TABLE_SIZE)).astype(int))
    dR, dB = gripper.gap_constants  # the same constants as the Python scalar path
    return _template("gripper.h").substitute(
        M=M, P=P, R=R, dB=_array(dB), dR=_array(dR), inv_dpdw=_array(dpdw[pick]), inv_p=_array(p_sorted[pick]),
        inv_w=_array(w_sorted[pick]), base_gap_mm=_c(base_gap_mm), opening_max_mm=_c(hi_w), opening_min_mm=_c(lo_w),
        pad_thickness_mm=_c(pad_thickness_mm), base_gap_text=f"{base_gap_mm:g}", table_size=len(pick),
        pad_text=f"{pad_thickness_mm:g}",
    )  # fmt: skip
