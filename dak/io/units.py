"""Pressure units: every unit a lab logs in, each converted to bar exactly. Light (no numpy, no pandas), so that the
command line's options can be built from it.

A table's pressure column is ``pressure_<key>`` and ``dak shape``'s option ``--pressure-<key>``, for each key of
:data:`PRESSURE_UNITS`; :data:`UNIT_NAMES` writes the unit in a sentence.
"""

from __future__ import annotations

from fractions import Fraction

from dak.core.exceptions import UsageError

#: bar per unit, exactly, from the units' definitions (``tests/io/test_units.py`` checks each against Pint's exact
#: conversion, ``pint.UnitRegistry(non_int_type=Fraction)``; Pint is not imported here, since building its registry
#: takes seconds and every ``dak`` command reads a pressure): 1 Pa = 1/100000 bar; 1 psi = 0.45359237 kg x 9.80665
#: m/s^2 / (0.0254 m)^2; 1 atm = 101325 Pa; 1 mmHg = 1 mm x 13595.1 kg/m^3 x 9.80665 m/s^2; 1 cmH2O and 1 inH2O =
#: 1 cm and 1 inch x 1000 kg/m^3 x 9.80665 m/s^2 (the conventional water column, as Pint and NIST define them)
PRESSURE_UNITS: dict[str, Fraction] = {
    "bar": Fraction(1),
    "mbar": Fraction(1, 1000),
    "kpa": Fraction(1, 100),
    "pa": Fraction(1, 100_000),
    "mpa": Fraction(10),
    "psi": Fraction("0.45359237") * Fraction("9.80665") / Fraction("0.0254") ** 2 / 100_000,
    "inh2o": Fraction("0.0254") * 1000 * Fraction("9.80665") / 100_000,
    "cmh2o": Fraction("0.01") * 1000 * Fraction("9.80665") / 100_000,
    "mmhg": Fraction("0.001") * Fraction("13595.1") * Fraction("9.80665") / 100_000,
    "atm": Fraction(101_325, 100_000),
}
PRESSURE_COLUMNS = {f"pressure_{unit}": unit for unit in PRESSURE_UNITS}
#: each unit as it is written in a sentence
UNIT_NAMES = {
    "bar": "bar",
    "mbar": "mbar",
    "kpa": "kPa",
    "pa": "Pa",
    "mpa": "MPa",
    "psi": "psi",
    "inh2o": "inH2O",
    "cmh2o": "cmH2O",
    "mmhg": "mmHg",
    "atm": "atm",
}


def unit_key(unit: str) -> str:
    """The key of a pressure unit as dak names it (``"kPa"`` is ``"kpa"``), checked.

    Raises
    ------
    UsageError
        For a unit dak does not know, naming those it does.
    """
    key = str(unit).strip().lower()
    if key not in PRESSURE_UNITS:
        raise UsageError(f"pressure unit must be one of {', '.join(UNIT_NAMES.values())}, not {unit!r}")
    return key


def bar_per_unit(unit: str) -> float:
    """Bar per one ``unit`` (any of :data:`UNIT_NAMES`, any case: ``"kPa"``, ``"mbar"``, ``"inH2O"``), as a float.

    Raises
    ------
    UsageError
        For another unit.
    """
    return float(PRESSURE_UNITS[unit_key(unit)])


def from_bar(pressure_bar: float, unit: str) -> float:
    """A pressure in bar in ``unit``, rounded to 10 significant digits (30 kPa, not 30.000000000004): how every
    table, sentence and figure shows a pressure in the data's unit."""
    return float(f"{float(pressure_bar) / bar_per_unit(unit):.10g}")
