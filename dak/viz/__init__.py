"""Everything drawn: the one style and ``savefig`` (:mod:`~dak.viz.style`), the paper's figures
(:mod:`~dak.viz.figures`) and the interactive explorer (:mod:`~dak.viz.explorer`)."""

from dak.core._lazy import lazy_submodules

__getattr__ = lazy_submodules(__name__, ("explorer", "figures", "style"))
