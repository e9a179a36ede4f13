"""An interval's confidence, one name everywhere: ``confidence=0.95`` for a 95 % interval or band.

statsmodels and scipy take the interval's ``alpha`` (``1 - confidence``); :func:`alpha_of` is the one
place that turns one into the other. A test's significance level (the F-tests that choose an order) is a
different quantity and keeps the name ``alpha``.
"""

from __future__ import annotations

import math

from dak.core.exceptions import UsageError


def alpha_of(confidence: float) -> float:
    """The ``alpha`` of a ``confidence`` interval: ``1 - confidence``, rounded to 12 decimals.

    The rounding gives statsmodels exactly the ``0.05`` it would be handed for ``confidence=0.95``
    (``1 - 0.95`` is ``0.050000000000000044`` in floating point), so that every interval is the one
    ``alpha=0.05`` gives, to the last digit.

    Raises
    ------
    UsageError
        For a confidence that is not strictly between 0 and 1.

    Examples
    --------
    >>> alpha_of(0.95)
    0.05
    """
    if not (isinstance(confidence, (int, float)) and math.isfinite(confidence) and 0 < confidence < 1):
        raise UsageError(f"confidence must lie strictly between 0 and 1, not {confidence!r}")
    return round(1.0 - float(confidence), 12)
