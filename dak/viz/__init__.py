"""Everything drawn: the one style and ``savefig`` (:mod:`~dak.viz.style`), the paper's figures
(:mod:`~dak.viz.figures`) and the interactive explorer (:mod:`~dak.viz.explorer`)."""

from dak.core._lazy import attach

__getattr__, __dir__ = attach(__name__, module_globals=globals())
