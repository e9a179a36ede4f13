"""Any pressure unit a lab logs in (issue 40): bar, mbar, kPa, Pa, MPa, psi, inH2O, cmH2O, mmHg and atm, as
``pressure_<unit>`` columns and ``--pressure-<unit>`` options, each converted exactly as Pint converts it."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from dak.io.units import PRESSURE_UNITS, UNIT_NAMES, bar_per_unit, unit_key


@pytest.fixture(scope="module")
def pint_exact():
    import pint

    return pint.UnitRegistry(non_int_type=Fraction)  # exact rational conversions


@pytest.mark.parametrize("key", sorted(PRESSURE_UNITS))
def test_each_unit_is_exactly_what_pint_makes_of_it(pint_exact, key):
    exact = pint_exact.Quantity(Fraction(1), UNIT_NAMES[key]).to("bar").magnitude
    assert PRESSURE_UNITS[key] == exact and bar_per_unit(UNIT_NAMES[key]) == float(exact)


def test_the_ten_units_and_a_refusal_that_names_them():
    assert set(UNIT_NAMES.values()) == {"bar", "mbar", "kPa", "Pa", "MPa", "psi", "inH2O", "cmH2O", "mmHg", "atm"}
    assert unit_key("kPa") == "kpa" and unit_key(" InH2O ") == "inh2o"
    from dak.core.exceptions import UsageError

    with pytest.raises(UsageError, match="must be one of bar, mbar, kPa, .*atm, not 'torr'"):
        unit_key("torr")


def test_an_angles_file_in_mbar_loads_in_bar_and_keeps_its_unit(tmp_path):
    from dak.io.inputs import load_angles, pressures_to_bar

    path = tmp_path / "angles.csv"
    path.write_text("pressure_mBar,chamber,phi_deg\n0,1,0.1\n450,1,20.0\n850,1,40.0\n")
    angles = load_angles(path)
    assert list(angles["pressure_bar"]) == [0.0, 0.45, 0.85] and angles.attrs["pressure_unit"] == "mbar"
    assert np.array_equal(pressures_to_bar(["1"], "kPa"), [0.01])  # a unit as written (raised KeyError before)


def test_a_column_in_an_unknown_unit_names_the_known_ones(tmp_path):
    from dak.core.exceptions import DataError
    from dak.io.inputs import load_angles

    path = tmp_path / "angles.csv"
    path.write_text("pressure_torr,chamber,phi_deg\n0,1,0.1\n")
    with pytest.raises(DataError, match="column 'pressure_torr'.*unit dak does not know.*pressure_mbar.*pressure_atm"):
        load_angles(path)


def test_dak_shape_takes_every_unit_and_a_number_typed_in_another_says_which(tmp_path, capsys):
    from dak.cli import main
    from dak.io.config import DATA_DIR

    model = tmp_path / "m.json"
    fit = ["fit", str(DATA_DIR / "table2_angles.csv"), "--geometry", str(DATA_DIR / "geometry.json"), "-o", str(model)]
    assert main([*fit, "--quiet"]) == 0
    capsys.readouterr()
    assert main(["shape", str(model), "--pressure-mbar", "450"]) == 0
    mbar = capsys.readouterr().out
    assert main(["shape", str(model), "--pressure", "0.45"]) == 0
    bar = capsys.readouterr().out
    assert (
        mbar.splitlines()[0].startswith("pressure_mbar,")
        and mbar.split("\n", 1)[1].replace("450.0,", "0.45,") == (bar.split("\n", 1)[1])
    )
    assert main(["shape", str(model), "--pressure", "450"]) == 2
    err = capsys.readouterr().err
    assert "--pressure 450 bar is outside the calibrated range" in err and "use --pressure-mbar if it is in mbar" in err
