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
    return f"""#define {M}_N_LINKS {n}
#define {M}_ORDER {width - 1}
#define {M}_P_MIN_BAR {_c(low)}
#define {M}_P_MAX_BAR {_c(high)}

/* coefficients b_Kj .. b_0j of each angle (highest power first, for Horner's scheme), deg and bar */
static const {R}_REAL {P}_coef_[{M}_N_LINKS][{M}_ORDER + 1] = {{
    {rows}}};
static const {R}_REAL {P}_length_mm_[{M}_N_LINKS] = {_array(model.kernel.lengths)};
static const {R}_REAL {P}_base_mm_[2] = {_array(model.kernel.base)};
static const {R}_REAL {P}_deg_ = ({R}_REAL)0.017453292519943295; /* pi / 180 */

static inline int {P}_status_({R}_REAL pressure_bar)
{{
    if (isnan(pressure_bar)) return -1;
    return (pressure_bar < ({R}_REAL){M}_P_MIN_BAR || pressure_bar > ({R}_REAL){M}_P_MAX_BAR) ? 1 : 0;
}}

/* Eq. 4/5: absolute angles phi_1..phi_N (deg) */
static inline int {P}_angles({R}_REAL pressure_bar, {R}_REAL phi_deg[{M}_N_LINKS])
{{
    int status = {P}_status_(pressure_bar);
    if (status < 0) return status;
    for (int j = 0; j < {M}_N_LINKS; ++j) {{
        {R}_REAL phi = 0;
        for (int k = 0; k <= {M}_ORDER; ++k) phi = phi * pressure_bar + {P}_coef_[j][k];
        phi_deg[j] = phi;
    }}
    return status;
}}

/* Eq. 7: relative angles q_i = phi_i - phi_(i-1), phi_0 = 0 (deg) */
static inline int {P}_relative_angles({R}_REAL pressure_bar, {R}_REAL q_deg[{M}_N_LINKS])
{{
    {R}_REAL phi[{M}_N_LINKS];
    int status = {P}_angles(pressure_bar, phi);
    if (status < 0) return status;
    q_deg[0] = phi[0];
    for (int j = 1; j < {M}_N_LINKS; ++j) q_deg[j] = phi[j] - phi[j - 1];
    return status;
}}

/* Eq. 6: joints A_0..A_N (mm) */
static inline int {P}_shape({R}_REAL pressure_bar, {R}_REAL x_mm[{M}_N_LINKS + 1], {R}_REAL y_mm[{M}_N_LINKS + 1])
{{
    {R}_REAL phi[{M}_N_LINKS], sx = 0, sy = 0;
    int status = {P}_angles(pressure_bar, phi);
    if (status < 0) return status;
    x_mm[0] = {P}_base_mm_[0];
    y_mm[0] = {P}_base_mm_[1];
    for (int j = 0; j < {M}_N_LINKS; ++j) {{
        {R}_REAL r = phi[j] * {P}_deg_;
        sx += {P}_length_mm_[j] * {R}_COS_(r);
        sy += {P}_length_mm_[j] * {R}_SIN_(r);
        x_mm[j + 1] = {P}_base_mm_[0] + sx;
        y_mm[j + 1] = {P}_base_mm_[1] + sy;
    }}
    return status;
}}
"""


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
    return f"""
/* ---- the gripper: two opposed fingers, bases {base_gap_mm:g} mm apart, pads {pad_thickness_mm:g} mm (dak.Gripper) ---- */
#define {M}_GRIPPER_BASE_GAP_MM {_c(base_gap_mm)}
#define {M}_PAD_THICKNESS_MM {_c(pad_thickness_mm)}
#define {M}_OPENING_MIN_MM {_c(lo_w)}
#define {M}_OPENING_MAX_MM {_c(hi_w)}
#define {M}_INVERSE_TABLE_SIZE {len(pick)}
#define {M}_MAX_ITERATIONS 60

/* the gap vector tip_0 - tip_1 = dB + dR (u, v), with (u, v) a finger's tip relative to its A0 */
static const {R}_REAL {P}_dR_[4] = {_array(dR)};
static const {R}_REAL {P}_dB_[2] = {_array(dB)};
/* the inverse opening on a grid: widths (increasing), pressures, d pressure / d width */
static const {R}_REAL {P}_inv_w_[{M}_INVERSE_TABLE_SIZE] = {_array(w_sorted[pick])};
static const {R}_REAL {P}_inv_p_[{M}_INVERSE_TABLE_SIZE] = {_array(p_sorted[pick])};
static const {R}_REAL {P}_inv_dpdw_[{M}_INVERSE_TABLE_SIZE] = {_array(dpdw[pick])};

/* fingertip gap (mm) and its derivative d gap / d P (mm/bar) at a pressure, no range check */
static inline void {P}_gap_and_slope_({R}_REAL p, {R}_REAL *gap, {R}_REAL *slope)
{{
    {R}_REAL u = 0, v = 0, du = 0, dv = 0, phi_r = 0, dphi_r = 0;
    for (int j = 0; j < {M}_N_LINKS; ++j) {{
        {R}_REAL phi = 0, dphi = 0;
        for (int k = 0; k <= {M}_ORDER; ++k) {{ /* value and derivative by Horner's scheme */
            dphi = dphi * p + phi;
            phi = phi * p + {P}_coef_[j][k];
        }}
        phi_r = phi * {P}_deg_;
        dphi_r = dphi * {P}_deg_;
        {R}_REAL c = {R}_COS_(phi_r), s = {R}_SIN_(phi_r);
        u += {P}_length_mm_[j] * c;
        v += {P}_length_mm_[j] * s;
        du -= {P}_length_mm_[j] * s * dphi_r;
        dv += {P}_length_mm_[j] * c * dphi_r;
    }}
    if ({M}_PAD_THICKNESS_MM != 0) {{ /* the gripping surface stands off the last link by the pad */
        {R}_REAL c = {R}_COS_(phi_r), s = {R}_SIN_(phi_r), t = ({R}_REAL){M}_PAD_THICKNESS_MM;
        u -= t * s;
        v += t * c;
        du -= t * c * dphi_r;
        dv -= t * s * dphi_r;
    }}
    {R}_REAL gx = {P}_dB_[0] + {P}_dR_[0] * u + {P}_dR_[1] * v;
    {R}_REAL gy = {P}_dB_[1] + {P}_dR_[2] * u + {P}_dR_[3] * v;
    {R}_REAL dgx = {P}_dR_[0] * du + {P}_dR_[1] * dv;
    {R}_REAL dgy = {P}_dR_[2] * du + {P}_dR_[3] * dv;
    *gap = {R}_SQRT_(gx * gx + gy * gy);
    *slope = (gx * dgx + gy * dgy) / *gap;
}}

/* the gripper's opening: the distance between the two fingertips (mm) */
static inline int {P}_opening({R}_REAL pressure_bar, {R}_REAL *tip_gap_mm)
{{
    {R}_REAL slope;
    int status = {P}_status_(pressure_bar);
    if (status < 0) return status;
    {P}_gap_and_slope_(pressure_bar, tip_gap_mm, &slope);
    return status;
}}

/* the pressure (bar) at which the opening is opening_mm: 0, or -1 for NaN, 2 for an unreachable opening
 * (outputs untouched). A cubic Hermite start from the table, then Newton steps kept inside a bracket
 * that bisection shrinks; at most {M}_MAX_ITERATIONS steps, never outside the calibrated range. */
static inline int {P}_pressure_for_opening({R}_REAL opening_mm, {R}_REAL *pressure_bar)
{{
    if (isnan(opening_mm)) return -1;
    if (opening_mm < ({R}_REAL){M}_OPENING_MIN_MM || opening_mm > ({R}_REAL){M}_OPENING_MAX_MM) return 2;
    int lo = 0, hi = {M}_INVERSE_TABLE_SIZE - 1;
    while (hi - lo > 1) {{ /* the table's interval holding the target */
        int mid = (lo + hi) / 2;
        if ({P}_inv_w_[mid] <= opening_mm) lo = mid; else hi = mid;
    }}
    {R}_REAL h = {P}_inv_w_[hi] - {P}_inv_w_[lo], t = (opening_mm - {P}_inv_w_[lo]) / h;
    {R}_REAL t2 = t * t, t3 = t2 * t;
    {R}_REAL p = (2 * t3 - 3 * t2 + 1) * {P}_inv_p_[lo] + (t3 - 2 * t2 + t) * h * {P}_inv_dpdw_[lo]
        + (-2 * t3 + 3 * t2) * {P}_inv_p_[hi] + (t3 - t2) * h * {P}_inv_dpdw_[hi];
    {R}_REAL a = {P}_inv_p_[lo], b = {P}_inv_p_[hi]; /* the pressures bracketing the root */
    if (a > b) {{ {R}_REAL swap = a; a = b; b = swap; }}
    for (int i = 0; i < {M}_MAX_ITERATIONS; ++i) {{
        if (!(p >= a && p <= b)) p = (a + b) / 2;
        {R}_REAL gap, slope;
        {P}_gap_and_slope_(p, &gap, &slope);
        {R}_REAL f = gap - opening_mm;
        /* the opening is monotone: its sign against the slope's tells which side the root is on */
        if ((f > 0) == (slope > 0)) b = p; else a = p;
        {R}_REAL step = (slope != 0) ? f / slope : (b - a);
        {R}_REAL next = p - step;
        if (!(next >= a && next <= b)) next = (a + b) / 2;
        if ({R}_FABS_(next - p) <= {R}_P_TOL_BAR_) {{ p = next; break; }}
        p = next;
    }}
    if (p < ({R}_REAL){M}_P_MIN_BAR) p = ({R}_REAL){M}_P_MIN_BAR;
    if (p > ({R}_REAL){M}_P_MAX_BAR) p = ({R}_REAL){M}_P_MAX_BAR;
    *pressure_bar = p;
    return 0;
}}
"""
