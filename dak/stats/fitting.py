"""One way in to fitting: the model ``dak fit`` writes, for any angles table, as :func:`dak.fit`.

:func:`fit` looks at the table and the order, and takes the one path that fits them:

- angles with a ``branch`` column (a video sweep's, from ``dak measure``): each branch on its own frames, the
  frames on hold left out (:func:`dak.stats.hysteresis.fit_branches`);
- ``order="auto"``: each angle's order by nested F-tests over orders 1-3
  (:func:`dak.stats.selection.fit_orders`, :func:`~dak.stats.selection.selected_model`);
- an order, or one per angle: one OLS per angle (:func:`dak.stats.regression.fit_curves`).

The command line (``dak fit``) and the app fit through it, so that a table gives the same model by every door.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from dak.core.exceptions import UsageError
from dak.core.geometry import Geometry
from dak.core.model import DAKModel

#: the order that asks for each angle's order to be chosen from the data
AUTO = "auto"


def fit(angles: pd.DataFrame, geometry: Geometry, order: int | Sequence[int] | str = 2) -> DAKModel:
    """Fit the DAK approximation functions phi_j(P) (Eq. 4/5) as ``dak fit`` does.

    Parameters
    ----------
    angles
        Long table from :func:`dak.load_angles` (``pressure_bar, chamber, phi_deg[, trial][, branch]``). Every row
        is an observation, so repeated trials are all fitted; with a ``branch`` column each branch is fitted on its
        own rows and ``hold`` is left out.
    geometry
        The mechanism's geometry (:func:`dak.load_geometry`; ``dak.paper.geometry()`` is the paper's finger).
    order
        Polynomial order of every angle (2 = the paper's M2, Eq. 5; 1 = M1, Eq. 4), one order per angle, or
        ``"auto"``: each angle's order chosen by nested F-tests (for a sweep's branches with three or more trials,
        by the mixed model's likelihood-ratio tests).

    Returns
    -------
    DAKModel
        Carries its statsmodels results (``model.fits``); a model of a sweep keeps both branches, the inflation's as
        its default.

    Raises
    ------
    DataError
        For angles that do not match the geometry, or a sweep with no row on a branch.
    UsageError
        For an order below 1, or as many orders as there are not angles.
    """
    from dak.stats import regression

    if not isinstance(geometry, Geometry):
        raise TypeError(f"fit(angles, geometry, order): geometry must be a Geometry, not {type(geometry).__name__}")
    auto = isinstance(order, str)
    if auto and order != AUTO:
        raise UsageError(f"order must be a whole number, one per angle, or 'auto', not {order!r}")
    if "branch" in angles.columns:
        from dak.stats.hysteresis import fit_branches

        if not auto and np.ndim(order) != 0:
            raise UsageError("a sweep's branches take one order for every angle, or 'auto'")
        return fit_branches(angles, geometry, None if auto else int(order))
    if auto:
        from dak.stats.selection import fit_orders, selected_model

        return selected_model(fit_orders(angles, geometry))
    return regression.fit_curves(angles, geometry, order)
