"""The paper's own data, by name, as ``skimage.data`` gives its images: Table 2's angles, the finger's geometry and
Tables 4-7's markers (``data/``, shipped with the package). The loaders of :mod:`dak.io.inputs` need a file; these
are the one place the paper's files are read without naming one.

>>> import dak
>>> model = dak.fit(dak.paper.angles(), dak.paper.geometry())
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

    from dak.core.geometry import Geometry


def angles() -> pd.DataFrame:
    """Table 2: the paper's measured angles phi_1..phi_7 at 0-1.2 bar, in long form
    (:func:`dak.io.inputs.load_angles` of ``data/table2_angles.csv``)."""
    from dak.io.config import ANGLES_CSV
    from dak.io.inputs import load_angles

    return load_angles(ANGLES_CSV)


def geometry() -> Geometry:
    """The paper's finger: seven links and the base A0 (:func:`dak.io.inputs.load_geometry` of
    ``data/geometry.json``)."""
    from dak.io.config import GEOMETRY_JSON
    from dak.io.inputs import load_geometry

    return load_geometry(GEOMETRY_JSON)


def validation() -> pd.DataFrame:
    """Tables 4-7: the markers A1..A7 measured in the paper's photographs at 0.3, 0.6, 0.9 and 1.1 bar
    (:func:`dak.io.inputs.load_validation` of ``data/validation_markers.csv``)."""
    from dak.io.config import VALIDATION_CSV
    from dak.io.inputs import load_validation

    return load_validation(VALIDATION_CSV)
