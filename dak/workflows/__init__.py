"""The work behind every front door: fit, shape, measure, export and report, from files or in-memory tables.

The command line (:mod:`dak.cli`, also ``python -m dak``) and the web app (:mod:`dak.app`) parse their input, call one function here and present what it returns; none of them imports another, and
nothing here imports them. One module per kind of work: :mod:`~dak.workflows.inputs` (the three
inputs of an analysis, checked together), :mod:`~dak.workflows.fitting` (``dak fit``, the app's
page 2), :mod:`~dak.workflows.shaping` (``dak shape``), :mod:`~dak.workflows.measuring`
(``dak detect``, ``dak measure``, ``dak calibrate-camera``), :mod:`~dak.workflows.outlining` (``dak outline``),
:mod:`~dak.workflows.exporting`
(``dak export``) and :mod:`~dak.workflows.reporting` (``dak report``, ``make report``).

Every function raises :class:`~dak.core.exceptions.DataError` for a bad file (naming it, and the row
and column where they apply) and :class:`~dak.core.exceptions.UsageError` for a bad option, before
anything is written; :func:`error_line` is the one line a front door shows for either.
"""

from __future__ import annotations

from dak.core._lazy import attach, public_submodules
from dak.io.units import UNIT_NAMES as PRESSURE_UNITS  # noqa: F401  (re-exported: the --pressure-<key> options)

#: the public submodules, read from the folder (a list kept by hand went stale)
MODULES = public_submodules(__name__)

__getattr__, __dir__ = attach(__name__, module_globals=globals())


def error_line(command: str, exc: BaseException) -> str:
    """The one line a front door prints for a bad input: ``dak COMMAND: error: MESSAGE``.

    Examples
    --------
    >>> from dak.core.exceptions import DataError
    >>> error_line("fit", DataError("negative pressure -0.1", "angles.csv", 3, "pressure_bar"))
    "dak fit: error: angles.csv, row 3 (line 4), column 'pressure_bar': negative pressure -0.1"
    """
    return f"dak {command}: error: {exc}"


#: set to 1 (``DAK_DEBUG=1``, or ``dak --debug``) to get the traceback of an unexpected error beside its one line
DEBUG_ENV = "DAK_DEBUG"


def unexpected_error_text(command: str, exc: BaseException, debug: bool | None = None) -> str:
    """What a front door shows for an error that is not a bad input (a bug): one line, ``dak COMMAND: error: Type:
    message``, and, when ``debug`` (by default: the environment variable :data:`DEBUG_ENV` is 1), the traceback
    after it, so that the bug can be reported; without it, a line saying how to get one."""
    import os
    import traceback

    line = f"dak {command}: error: {type(exc).__name__}: {exc}"
    if debug is None:
        debug = os.environ.get(DEBUG_ENV, "") not in ("", "0")
    if not debug:
        return line + f"\n(this looks like a bug in dak: run again with {DEBUG_ENV}=1 for its traceback to report it)"
    return line + "\n" + "".join(traceback.format_exception(type(exc), exc, exc.__traceback__)).rstrip()
