"""Checks for the classroom pack (``notebooks/teaching/``): each says what is right, or what is wrong and why.

Each exercise notebook ends its tasks with a check cell, ``dak.teaching.check_...(answer)``. A
check recomputes the answer with the project's own code (statsmodels fits, :mod:`dak.core`,
:mod:`dak.baselines`) and returns a :class:`~dak.teaching.checks.Check`. A notebook shows it as a line starting with
✓ or ✗. When the answer is wrong, the check tries the typical mistakes one by one and, when one
of them reproduces the answer, names it in a hint:

- the paper's own φ_{i-1} misprint in Eq. 6 (the tables were computed with φ_i);
- degrees against radians;
- forgetting the rest point (P = 0, φ = 0), which Table 2 does not print;
- S computed with n instead of n − p (and its relatives: n − 1, the variance for the deviation);
- in adjusted R², plain R², or n in place of n − p;
- ``numpy.polyfit``'s highest-power-first order, a missing A0, swapped sine and cosine.

An answer left as ``...`` gets "not answered yet". With ``DAK_TEACHING_STRICT=1`` in the
environment a failed check raises :class:`AssertionError` instead (the tests run the solutions so).

``python -m dak.teaching handout DIR`` writes the exercise notebooks without their solutions
(:func:`~dak.teaching.handout.write_handout`), which is what an instructor hands out.

One module per exercise: :mod:`~dak.teaching.fitting` (1, fit the angles), :mod:`~dak.teaching.kinematics`
(2, write Eq. 6), :mod:`~dak.teaching.curvature` (3, constant curvature); :mod:`~dak.teaching.checks` holds
what every check shares, :mod:`~dak.teaching.handout` the handout. Every check is a name of this package:
``dak.teaching.check_s(S)``.
"""

from dak.stats.metrics import marker_errors_mm
from dak.teaching.checks import RTOL, SOLUTIONS_DIR, STRICT_ENV, TEACHING_DIR, Check
from dak.teaching.curvature import (
    WHY_CHOICES,
    check_arc,
    check_eq2_coefficients,
    check_marker_error,
    check_why_constant_curvature_fails,
)
from dak.teaching.fitting import (
    REST_POINT_HINT,
    check_adjusted_r2,
    check_coefficients,
    check_residual_reading,
    check_s,
    residual_pattern,
)
from dak.teaching.handout import exercise_notebook, exercise_source, main, write_handout
from dak.teaching.kinematics import check_forward_kinematics, check_relative_angles

__all__ = [
    "RTOL",
    "REST_POINT_HINT",
    "SOLUTIONS_DIR",
    "STRICT_ENV",
    "TEACHING_DIR",
    "WHY_CHOICES",
    "Check",
    "check_adjusted_r2",
    "check_arc",
    "check_coefficients",
    "check_eq2_coefficients",
    "check_forward_kinematics",
    "check_marker_error",
    "check_relative_angles",
    "check_residual_reading",
    "check_s",
    "check_why_constant_curvature_fails",
    "exercise_notebook",
    "exercise_source",
    "main",
    "marker_errors_mm",
    "residual_pattern",
    "write_handout",
]

from dak.core._lazy import attach  # noqa: E402 - after the names it lists

__getattr__, __dir__ = attach(__name__, module_globals=globals())  # every submodule, on first access
