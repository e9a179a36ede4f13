"""Shared fixtures: the paper's data and the fitted models."""

from __future__ import annotations

import pytest

import dak


@pytest.fixture(scope="session")
def geometry():
    return dak.load_geometry()


@pytest.fixture(scope="session")
def angles():
    return dak.load_angles()


@pytest.fixture(scope="session")
def validation():
    return dak.load_validation()


@pytest.fixture(scope="session")
def model_m2(angles, geometry):
    return dak.fit(angles, order=2, geometry=geometry)


@pytest.fixture(scope="session")
def table3(angles):
    return dak.coefficient_table(angles)
