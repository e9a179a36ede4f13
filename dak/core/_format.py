"""Numbers in messages, printed at a precision that shows how they differ."""

from __future__ import annotations


def distinct(value: float, *bounds: float, digits: int = 6) -> tuple[str, ...]:
    """``value`` and ``bounds`` as text (``%g``), with as many significant digits as show ``value`` apart from each.

    ``pressure 1.03421 bar is outside 0-1.03421 bar`` says nothing; ``1.034213594 ... 0-1.034213593975`` does. From
    ``digits`` significant digits up to 16, the fewest at which ``value`` reads differently from every bound it
    differs from; beyond that, each number's shortest text that reads back exactly (``repr``).
    """
    numbers = (float(value), *(float(b) for b in bounds))
    for n in range(digits, 17):
        texts = tuple(f"{x:.{n}g}" for x in numbers)
        if all(texts[0] != t for t, b in zip(texts[1:], numbers[1:]) if b != numbers[0]):
            return texts
    return tuple(repr(x) for x in numbers)


def users_stacklevel() -> int:
    """The ``stacklevel`` that makes a warning raised by the caller name the first line outside the ``dak`` package
    (the user's call, however deep inside ``dak`` it was made), for ``warnings.warn`` called by the function that
    calls this."""
    import sys
    from pathlib import Path

    package = str(Path(__file__).resolve().parents[1])
    frame, level = sys._getframe(1), 1
    while frame is not None and str(Path(frame.f_code.co_filename).resolve()).startswith(package):
        frame, level = frame.f_back, level + 1
    return level
