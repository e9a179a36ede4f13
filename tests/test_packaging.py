"""Packaging: declared dependencies cover every import, subpackages load from ``import dak``, the README maps the layout."""

from __future__ import annotations

import ast
import importlib
import re
import subprocess
import sys
import tomllib
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest

import dak
from dak.io.config import ROOT

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def _name(requirement: str) -> str:
    """The normalised distribution name of a requirement (``"dak[report]"`` -> ``"dak"``)."""
    return re.split(r"[\[<>=!~; ]", requirement, maxsplit=1)[0].lower().replace("_", "-")


def _third_party_imports(folder: Path) -> dict[str, set[str]]:
    """Top-level modules imported by the files under ``folder`` that are neither stdlib nor dak, with the files."""
    found: dict[str, set[str]] = {}
    for path in folder.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            for name in names:
                top = name.split(".")[0]
                local = any((ROOT / d / f"{top}.py").exists() for d in ("tests", "benchmarks"))  # their own helpers
                if top not in sys.stdlib_module_names and top != "dak" and not local:
                    found.setdefault(top, set()).add(str(path.relative_to(ROOT)))
    return found


def _distributions(modules: dict[str, set[str]]) -> dict[str, set[str]]:
    mapping = packages_distributions()
    out: dict[str, set[str]] = {}
    for module, files in modules.items():
        assert module in mapping, f"{module} (imported by {sorted(files)}) is not installed"
        for dist in mapping[module]:
            out.setdefault(dist.lower().replace("_", "-"), set()).update(files)
    return out


def test_every_import_of_the_package_is_a_declared_dependency():
    declared = {_name(r) for r in PYPROJECT["project"]["dependencies"]}
    declared |= {_name(r) for extra in ("report", "app") for r in PYPROJECT["project"]["optional-dependencies"][extra]}
    missing = {d: f for d, f in _distributions(_third_party_imports(ROOT / "dak")).items() if d not in declared}
    assert not missing, f"imported but not declared in pyproject.toml: {missing}"


def test_core_dependencies_are_what_the_package_needs_outside_its_jupyter_modules():
    core = {_name(r) for r in PYPROJECT["project"]["dependencies"]}
    imports = _third_party_imports(ROOT / "dak")
    optional = ("dak/report/", "dak/viz/explorer.py", "dak/app/", "dak/teaching/")  # need the report extra
    needed = {m: f for m, f in imports.items() if {x for x in f if not x.startswith(optional)}}
    assert set(_distributions(needed)) == core


def test_every_import_of_the_tests_is_declared_in_the_test_extra():
    extras = PYPROJECT["project"]["optional-dependencies"]
    # the test extra takes dak[report] and dak[app] (the browser tests serve the app), so their packages count too
    declared = {
        _name(r) for r in PYPROJECT["project"]["dependencies"] + extras["report"] + extras["app"] + extras["test"]
    }
    used = _distributions(_third_party_imports(ROOT / "tests") | _third_party_imports(ROOT / "benchmarks"))
    missing = {d: f for d, f in used.items() if d not in declared}
    assert not missing, f"imported by the tests but not in the 'test' extra: {missing}"


def test_every_declared_dependency_is_pinned_in_environment_txt():
    pins = {
        _name(line)
        for line in (ROOT / "environment.txt").read_text().splitlines()
        if line and not line.startswith(("#", "-e"))
    }
    extras = PYPROJECT["project"]["optional-dependencies"]
    declared = {_name(r) for r in PYPROJECT["project"]["dependencies"] + sum(extras.values(), [])} - {"dak"}
    assert declared <= pins, declared - pins
    assert all("==" in line for line in (ROOT / "environment.txt").read_text().splitlines() if line[:1].isalpha())


def test_import_dak_then_every_subpackage():
    """In a fresh interpreter: ``import dak``, then ``dak.<name>`` for every subpackage CONTRIBUTING.md's layout names."""
    code = "import dak\nfor name in dak.SUBPACKAGES:\n    print(getattr(dak, name).__name__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == [f"dak.{name}" for name in dak.SUBPACKAGES]
    layout = (ROOT / "CONTRIBUTING.md").read_text()
    assert all(f"\ndak.{name} " in layout for name in dak.SUBPACKAGES)


def test_submodules_load_lazily_from_their_subpackage():
    assert dak.stats.uncertainty is importlib.import_module("dak.stats.uncertainty")
    assert dak.core.DAKModel is dak.DAKModel
    with pytest.raises(AttributeError):
        dak.stats.no_such_module  # noqa: B018


def _modules() -> list[str]:
    """Every module of the package as a dotted name, e.g. ``dak.core._format``."""
    names = []
    for path in sorted((ROOT / "dak").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def test_the_readme_is_a_front_page():
    """150 lines at most: what dak is, the two commands, where each user starts; the rest is in the docs."""
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 150
    assert "make report" in readme and "make test" in readme and "make docs" in readme and "CONTRIBUTING.md" in readme


def test_the_layout_names_every_module_in_one_line_each():
    """CONTRIBUTING.md's layout (which the documentation's developer page includes)."""
    readme = (ROOT / "CONTRIBUTING.md").read_text()
    section = readme.split("## Layout", 1)[1].split("\n## ", 1)[0]
    block = section.split("```", 2)[1]
    lines = [line for line in block.splitlines() if line.strip()]
    listed = [line.split()[0] for line in lines if line.startswith("dak")]
    assert sorted(listed) == _modules() and len(set(listed)) == len(listed), (
        "CONTRIBUTING.md's layout must list every module of the package, one line each"
    )
    for line in lines:
        if line.startswith("dak"):
            assert len(line.split(None, 1)) == 2, f"no description: {line}"


# -- the wheel, installed where there is no checkout ------------------------------------------------------
def _readme_python_example() -> str:
    """The first Python block of the documentation's "The Python API", as printed."""
    section = (ROOT / "docs" / "guide" / "python.md").read_text().split("# The Python API", 1)[1]
    return section.split("```python\n", 1)[1].split("```", 1)[0]


def test_listed_packages_are_the_package_folders():
    """pyproject lists the packages (data/ is mapped in as dak._data); a new subpackage must be added there."""
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    folders = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "dak").rglob("__init__.py")}
    # and the folders of data files, each a package of its own so that setuptools ships it without a warning
    data = {name for name in listed if name.startswith(("dak._data", "dak.templates."))}
    shipped = {
        f"dak._data.{'.'.join(p.relative_to(ROOT / 'data').parts)}" for p in (ROOT / "data").iterdir() if p.is_dir()
    }
    assert listed == folders | data and {"dak._data.examples", "dak._data.paper_reported"} <= data
    templates = {".".join(p.relative_to(ROOT).parts) for p in (ROOT / "dak" / "templates").rglob("*") if p.is_dir()}
    assert {t for t in templates if any(f.is_file() for f in (ROOT / Path(*t.split("."))).iterdir())} <= data
    assert shipped <= data
    assert PYPROJECT["tool"]["setuptools"]["package-dir"] == {"dak._data": "data"}


@pytest.mark.slow
def test_the_wheel_finds_its_own_data_outside_the_checkout(tmp_path):
    """Build the wheel offline, install it in a fresh venv away from the checkout, run the README's example.

    The fresh venv sees the project venv's third-party packages through a ``.pth`` line (no network, no
    second install of numpy and friends); it does not see the checkout, whose editable finder is not loaded.
    """
    import shutil

    source = tmp_path / "source"  # a copy, so the build's build/ and egg-info stay out of the checkout
    source.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, source / name)
    for folder in ("dak", "data"):
        shutil.copytree(ROOT / folder, source / folder, ignore=shutil.ignore_patterns("__pycache__"))
    wheels = tmp_path / "wheels"
    build = [
        sys.executable,
        "-m",
        "pip",
        "wheel",
        "--no-deps",
        "--no-build-isolation",
        "--no-index",
        "-q",
        "-w",
        wheels,
        source,
    ]
    subprocess.run([str(a) for a in build], check=True, capture_output=True, text=True)
    (wheel,) = wheels.glob("dak-*.whl")
    env_dir = tmp_path / "fresh"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", env_dir], check=True)
    python = env_dir / "bin" / "python"
    site = Path(
        subprocess.run(
            [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    )
    install = [sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-index", "-q", wheel]
    subprocess.run([str(a) for a in install], check=True, capture_output=True, text=True)
    project_site = next(p for p in map(Path, sys.path) if p.name == "site-packages" and (p / "numpy").is_dir())
    (site / "zz_project_deps.pth").write_text(f"{project_site}\n")
    work = tmp_path / "elsewhere"
    work.mkdir()
    code = f"import dak\nassert dak.__file__.startswith({str(site)!r}), dak.__file__\n" + _readme_python_example()
    ran = subprocess.run([python, "-c", code], cwd=work, capture_output=True, text=True)
    assert ran.returncode == 0, ran.stderr[-3000:]
    assert (work / "model.json").exists()
    # the command line on a user's files works; what needs the notebooks says so in one line
    dak_cli = env_dir / "bin" / "dak"
    fit = subprocess.run(
        [
            dak_cli,
            "fit",
            ROOT / "data" / "examples" / "angles_long.csv",
            "--geometry",
            ROOT / "data" / "examples" / "geometry.json",
            "-o",
            work / "m.json",
        ],
        capture_output=True,
        text=True,
    )
    assert fit.returncode == 0 and (work / "m.json").exists(), fit.stderr
    report = subprocess.run([dak_cli, "report", "--out", work / "r"], cwd=work, capture_output=True, text=True)
    assert report.returncode == 2 and report.stderr.count("\n") == 1, report.stderr
    assert "dak report needs the notebooks of a checkout of the repository" in report.stderr
    # a student's handout checks run from the wheel: they read the paper's data it carries
    check = "from dak import teaching\nprint(teaching.check_residual_reading('M1'))"
    ran = subprocess.run([python, "-c", check], cwd=work, capture_output=True, text=True)
    assert ran.returncode == 0 and ran.stdout.startswith("✓"), ran.stderr[-2000:]
    for module in ("dak.app", "dak.teaching"):
        args = [python, "-m", module] + (["handout", work / "h"] if module == "dak.teaching" else [])
        ran = subprocess.run(args, cwd=work, capture_output=True, text=True)
        assert (
            ran.returncode == 2 and "needs the notebooks of a checkout" in ran.stderr and "Traceback" not in ran.stderr
        ), ran.stderr
