"""Measuring the markers in photographs (Section 4.2, Figure 9; method steps b and d).

:mod:`~dak.vision.render` draws photographs of a finger of known shape (synthetic, for tests and
teaching); :mod:`~dak.vision.measure` finds the markers in any photograph, identifies them from the
geometry, and maps them to the actuator frame.
"""

from dak.core._lazy import lazy_submodules

__getattr__ = lazy_submodules(__name__, ("measure", "render"))
