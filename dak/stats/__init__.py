"""Statistics on top of statsmodels: the per-angle regressions (:mod:`~dak.stats.regression`), order
selection (:mod:`~dak.stats.selection`), uncertainty (:mod:`~dak.stats.uncertainty`), the shape error model checked out of sample
(:mod:`~dak.stats.calibration`), checks of the data against the model's assumptions (:mod:`~dak.stats.checks`) and the
validation metrics of Tables 4-7 (:mod:`~dak.stats.metrics`)."""

from dak.core._lazy import attach

__getattr__, __dir__ = attach(__name__, module_globals=globals())
