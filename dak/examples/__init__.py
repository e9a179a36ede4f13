"""Synthetic photographs and videos of a finger of known shape: what the tests, examples and benchmarks measure.

:mod:`~dak.examples.render` draws a finger seen square-on and :mod:`~dak.examples.scene` photographs as
hard as real ones (tilt, lens, beads with highlights, a hand, a date stamp); :mod:`~dak.examples.photographs`
draws the committed photographs again and :mod:`~dak.examples.sweep` the committed video sweep.
They draw; they never measure. :mod:`dak.vision`, which measures, never imports them, so that nothing
the measurement does can lean on how a test picture was drawn.
"""

from __future__ import annotations

from dak.core._lazy import attach, public_submodules

#: the public submodules, read from the folder (a list kept by hand went stale)
MODULES = public_submodules(__name__)

__getattr__, __dir__ = attach(__name__, module_globals=globals())
