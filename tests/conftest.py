"""Shared fixtures: the paper's data, the fitted models, and one report built for the whole session."""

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
def models(angles, geometry):
    """The paper's M1 and M2, fitted once for the session."""
    return dak.fit_models(angles, geometry)


@pytest.fixture(scope="session")
def model_m2(models):
    return models["M2"]


@pytest.fixture(scope="session")
def table3(models):
    return dak.coefficient_table(models)


@pytest.fixture(scope="session")
def built_report(tmp_path_factory):
    """The full report (every notebook executed), built once into a temporary folder."""
    from dak.report import build

    out = tmp_path_factory.mktemp("report")
    build(out, log=lambda *_: None)
    return out
