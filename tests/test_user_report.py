"""A report on someone else's actuator quotes only that actuator: its name, its numbers, never the paper's.

Two kinds of check. The static one reads the committed notebooks: every markdown cell that is not tagged
``paper-reading`` (the cells a report on other data keeps, :func:`dak.report.select_cells`) states no number
but references (equations, sections, tables, figures, confidence levels) and the example's own inputs, so
every result a user's report shows is printed by a code cell from that user's data. The built ones run
``dak report`` as the README prints it, with and without its markers (the example is a 5-chamber actuator logged in kPa
with three named trials, ``run-A`` to ``run-C``), and read what they wrote.
"""

from __future__ import annotations

import json
import re
import shlex
import stat
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from dak.io.config import ROOT
from dak.report import PAPER_TAG, notebook_paths

NOTEBOOKS = notebook_paths()

#: what a sentence may cite without quoting a result
REFERENCES = [
    r"^# \d\d ·",
    r"Eqs?\. \d+(?:[-/]\d+)*(?: and \d+)?",
    r"Sections? \d+(?:\.\d+)?(?:(?:, | and )\d+(?:\.\d+)?)*",
    r"Tables? \d+(?:-\d+)?(?:(?:, | and )\d+(?:-\d+)?)*",
    r"Figures? \d+[a-d]?(?:-[a-d\d]+)?(?:(?:, | and )\d+)*",
    r"\b\d\d-[a-z][a-z-]*",
    r"notebooks? \d\d(?: and \d\d)?",
    r"Actuators\*?\*? 2022, 11\(2\), 58",
    r"10\.3390/act11020058",
    r"\b(?:5|50|80|90|95)%",
    r"orders? 1-3",
    r"orders 1, 2 and 3",
    r"page \d of the app",
]
#: the inputs an example sets (not results): each notebook's own
INPUTS = {
    "06": ["| 2 |", "| 1 |", "| 4 |"],  # the baselines' parameter counts, by definition
    "07": [
        "100 mm apart",
        "pad thickness 0",
        "tomato 25 mm",
        "strawberry 35 mm",
        "plum 50 mm",
        "plus 10 mm of clearance",
        "in 5 mm steps",
    ],
    "08": [],
    "09": ["at 10 px/mm"],
    "11": [
        "12 pressures",
        "5-chamber",
        "30 frames per second",
        "6 px/mm",
        "3 mm red beads",
        "8° out of square",
        "over 0.3 s",
        "below 0.05",
        "at 0.5 bar",
        "80 mm apart",
        "trials − 1",
    ],
}
NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?![\w])")


def _numbers_in_prose(text: str, stem: str) -> list[str]:
    """The numbers a markdown cell states, after its math, code, links, references and inputs are taken out."""
    text = re.sub(r"\$\$.*?\$\$", " ", text, flags=re.S)
    text = re.sub(r"\$[^$]*\$", " ", text)
    text = re.sub(r"`[^`]*`", " ", text)
    text = re.sub(r"\]\([^)]*\)", "]", text)
    for phrase in INPUTS.get(stem[:2], []):
        text = text.replace(phrase, " ")
    for pattern in REFERENCES:
        text = re.sub(pattern, " ", text, flags=re.M)
    return [m.group(0) for m in NUMBER.finditer(text)]


def _kept_markdown(path: Path) -> list[dict]:
    nb = json.loads(path.read_text())
    return [c for c in nb["cells"] if c["cell_type"] == "markdown" and PAPER_TAG not in c["metadata"].get("tags", [])]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_the_prose_a_users_report_keeps_quotes_no_result(path):
    quoted = {
        c["id"]: found for c in _kept_markdown(path) if (found := _numbers_in_prose("".join(c["source"]), path.stem))
    }
    assert not quoted, (
        f"{path.name}: markdown cells a user's report keeps state numbers {quoted}; print them from a code cell, "
        f"or tag the cell {PAPER_TAG!r} if it reads the paper's finger"
    )


def test_the_scan_finds_a_quoted_result():
    """The scan is not blind: the paper's readings it must catch, and references it must let pass."""
    assert _numbers_in_prose("M2's $S$ for $\\varphi_5$ (0.33 deg) is the smallest", "04") == ["0.33"]
    assert _numbers_in_prose("With n = 13 points per angle", "05") == ["13"]
    assert _numbers_in_prose("as Eq. 6 and Tables 4-7 do, at 95% (Section 4.1; notebook 05)", "04") == []


# -- reports built on other data ---------------------------------------------------------------------------
README_REPORT = re.compile(r"^dak report --angles .*?--out my_report$", re.M | re.S)


def _readme_report_command() -> list[str]:
    """The README's ``dak report`` example, exactly as printed (its line continuation joined)."""
    block = README_REPORT.search((ROOT / "README.md").read_text())
    assert block, "the README no longer prints the dak report example"
    return shlex.split(block.group(0).replace("\\\n", " "))


def _readme_lines(*starts: str) -> list[str]:
    """The lines of the README's "your own actuator" block that start with ``starts``, as printed (no comment)."""
    section = (ROOT / "README.md").read_text().split("## Your own actuator, from the command line", 1)[1]
    block = section.split("```sh\n", 1)[1].split("```", 1)[0]
    return [line.split("#", 1)[0].strip() for line in block.splitlines() if line.startswith(starts)]


def _run_as_printed(command: str, cwd: Path) -> subprocess.CompletedProcess:
    """A README line run in a shell, in ``cwd``, with the venv's ``dak`` first on the path."""
    env = {"PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin"}
    return subprocess.run(command, shell=True, cwd=cwd, capture_output=True, text=True, env=env)


def test_the_readme_fit_and_shape_lines_exactly_as_printed(tmp_path):
    """``dak fit`` and ``dak shape`` of the README's "your own actuator" block, each line as printed; ``dak fit``
    prints the fit, one line per angle with its order, n, adjusted R² and S."""
    lines = _readme_lines("dak fit", "dak shape")
    assert len(lines) == 2
    (tmp_path / "data").symlink_to(ROOT / "data")
    for command in lines:
        ran = _run_as_printed(command, tmp_path)
        assert ran.returncode == 0, (command, ran.stderr)
        if command.startswith("dak fit"):
            summary = ran.stdout.splitlines()
            assert summary[0].split() == ["angle", "order", "n", "adj.", "R2", "S", "(deg)"] and len(summary) == 6
            assert summary[1].split()[:3] == ["phi1", "2", "33"]
    shape = pd.read_csv(tmp_path / "shape.csv")
    assert list(shape.columns)[:2] == ["pressure_kpa", "joint"] and sorted(shape["pressure_kpa"].unique()) == [
        20,
        50,
        80,
    ]
    assert shape["joint"].max() == 5


def _dak(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "dak", *args[1:]], cwd=cwd, capture_output=True, text=True)


def _visible_text(page: Path) -> str:
    """The words of an HTML report, without tags and scripts, whitespace collapsed."""
    text = page.read_text()
    text = re.sub(r"<(script|style)\b.*?</\1>", " ", text, flags=re.S)
    text = re.sub(r"<[^>]+>", " ", text)
    return " ".join(text.replace("&#x27;", "'").replace("&amp;", "&").split())


def _paper_readings() -> list[str]:
    """A sentence of every ``paper-reading`` cell, as it would appear in a report."""
    phrases = []
    for path in NOTEBOOKS:
        for cell in json.loads(path.read_text())["cells"]:
            if PAPER_TAG in cell["metadata"].get("tags", []):
                words = " ".join(re.sub(r"[*$`]", "", "".join(cell["source"])).split())
                phrases.append((path.stem, words[:60]))
    return phrases


def _check_a_users_report(out: Path, name: str, n_points: int) -> None:
    """What every user's report must be: complete, readable by others, and about that actuator only."""
    html = sorted(p.stem for p in (out / "html").glob("*.html"))
    assert html == [p.stem for p in NOTEBOOKS]
    for path in [out / "index.html", *(out / "tables").iterdir(), *(out / "html").glob("*.html")]:
        assert stat.S_IMODE(path.stat().st_mode) & 0o044 == 0o044, f"{path} is not readable by others"
    index = _visible_text(out / "index.html")
    assert f"{name}: its DAK model" in index and "reproduction of the DAK model" not in index
    assert "Of the paper" not in index and not (out / "tables" / "claims.csv").exists()
    pages = {p.stem: _visible_text(p) for p in (out / "html").glob("*.html")}
    for stem, phrase in _paper_readings():
        assert phrase not in pages[stem], f"{stem} keeps a reading of the paper's finger: {phrase!r}"
    assert name in pages["01-data-import"]
    # numbers the report states are this actuator's, from its own data and tables
    assert f"n = {n_points} points per angle" in pages["05-uncertainty"]
    accuracy = pd.read_csv(out / "tables" / "image_accuracy.csv")
    assert f"Markers measured in {accuracy['pressure_bar'].nunique()} synthetic photographs" in index


EXAMPLE_GEOMETRY = ROOT / "data" / "examples" / "geometry.json"


def _example_points_per_angle() -> int:
    from dak.io.inputs import load_angles

    angles = load_angles(ROOT / "data" / "examples" / "angles_long.csv")
    return int(angles.groupby("chamber").size().max())


def test_the_readme_example_is_a_five_chamber_actuator_in_kpa_with_named_trials():
    """The example the report tests run is the kind of data the issue names: 5 chambers, kPa, trials run-A..C."""
    from dak.io.inputs import load_angles

    angles = load_angles(ROOT / "data" / "examples" / "angles_long.csv")
    assert angles.attrs["pressure_unit"] == "kpa" and angles["chamber"].nunique() == 5
    assert sorted(angles["trial"].unique()) == ["run-A", "run-B", "run-C"] and _example_points_per_angle() == 33


@pytest.mark.slow
@pytest.mark.xdist_group("cli_report")
def test_the_readme_report_example_exactly_as_printed(tmp_path):
    """The README's command, run where the README's relative paths hold, into my_report, with validation markers."""
    command = _readme_report_command()
    (tmp_path / "data").symlink_to(ROOT / "data")
    (fit,) = _readme_lines("dak fit")  # the model the report is built with, as the README makes it first
    assert _run_as_printed(fit, tmp_path).returncode == 0
    assert command[command.index("--model") + 1] == "model.json" and "-o model.json" in fit
    result = _dak(command + ["--jobs", "2"], tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    out = tmp_path / "my_report"
    lines = result.stderr.splitlines()
    assert [line.split()[0] for line in lines] == [p.name for p in NOTEBOOKS] and "FAILED" not in result.stderr
    _check_a_users_report(out, json.loads(EXAMPLE_GEOMETRY.read_text())["name"], _example_points_per_angle())
    tables = {p.name for p in (out / "tables").iterdir()}
    assert {"validation.csv", "validation_summary.csv", "position_uncertainty.csv", "shape_coverage.csv"} <= tables
    assert len(pd.read_csv(out / "tables" / "validation.csv")) == 2 * 5  # two pressures, five joints
    assert "2 pressures" in _visible_text(out / "index.html")


@pytest.mark.slow
@pytest.mark.xdist_group("cli_report")
def test_the_readme_report_example_without_markers(tmp_path):
    """The same command without ``--validation``, through ``python -m dak report`` (the same program as ``dak report``)."""
    command = _readme_report_command()
    (fit,) = _readme_lines("dak fit")
    (tmp_path / "data").symlink_to(ROOT / "data")
    assert _run_as_printed(fit, tmp_path).returncode == 0
    i = command.index("--validation")
    args = [ROOT / a if a.startswith("data/") else a for a in command[2:i] + command[i + 2 :]]
    args = [tmp_path / a if a == "model.json" else a for a in args]
    out = tmp_path / "my_report"
    args = [*args[:-1], out, "--jobs", "2"]
    result = subprocess.run([sys.executable, "-m", "dak", "report", *map(str, args)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-3000:]
    # one line per notebook with its time, and nothing else (no kernel warnings)
    lines = result.stderr.splitlines()
    assert [line.split()[0] for line in lines] == [p.name for p in NOTEBOOKS], result.stderr
    assert all(line.endswith(" s") for line in lines) and result.stdout == ""
    _check_a_users_report(out, json.loads(EXAMPLE_GEOMETRY.read_text())["name"], _example_points_per_angle())
    t3 = pd.read_csv(out / "tables" / "table3.csv")
    assert list(t3["angle"].unique()) == [f"phi{j}" for j in range(1, 6)]
    tables = {p.name for p in (out / "tables").iterdir()}
    assert {"table3.csv", "model_selection.csv", "prediction_intervals.csv", "baselines_angles.csv"} <= tables
    assert (
        not {"validation.csv", "position_uncertainty.csv", "shape_coverage.csv"} & tables
    )  # no markers, no validation
    assert (out / "figures" / "fig08_shapes.pdf").exists()
    index = (out / "index.html").read_text()  # the gallery of this actuator: a card per report, no paper ledger
    assert index.count('class="card"') == len(NOTEBOOKS) and 'class="claims"' not in index
    assert "5 link angles, calibrated over 0-80 kPa" in index  # the unit the example was logged in
    assert sorted(p.name for p in (out / "html" / "supplement").glob("*.html")) == [f"{p.stem}.html" for p in NOTEBOOKS]


PSI_BAR = 0.0689475729316836  # 1 psi in bar


def _actuator(folder: Path, n: int, link_mm: float, unit: str, top: float, coefficients=None) -> tuple[Path, Path]:
    """A synthetic actuator of ``n`` chambers logged in ``unit`` up to ``top``, three trials in one file."""
    import numpy as np

    from dak.synthetic import default_coefficients, make_angles, make_geometry

    folder.mkdir()
    given = np.linspace(0.0, top, 11)
    to_bar = {"psi": PSI_BAR, "kpa": 0.01, "bar": 1.0}[unit]
    coef = default_coefficients(n) if coefficients is None else np.asarray(coefficients, float)
    angles = make_angles(coef, given * to_bar, trials=3, seed=n)
    angles = angles.drop(columns="pressure_bar")
    angles.insert(0, f"pressure_{unit}", np.tile(np.repeat(given, 1), n * 3))
    angles.to_csv(folder / "angles.csv", index=False)
    geometry = make_geometry(n, link_mm).to_dict() | {"name": f"{n}-chamber test finger"}
    (folder / "geometry.json").write_text(json.dumps(geometry))
    return folder / "angles.csv", folder / "geometry.json"


@pytest.mark.slow
@pytest.mark.xdist_group("cli_report")
@pytest.mark.parametrize(
    ("n", "link_mm", "unit", "top", "coefficients"),
    [
        (4, 15.0, "psi", 15.0, None),  # 15 psi is 1.0342135939752541 bar: rounding lifted it past the range
        (1, 60.0, "kpa", 60.0, [[-0.1, 182.0, -64.0]]),  # at 100 mm the single benders' tips cross
        (3, 20.0, "bar", 1.037, None),  # a top that is not a round number in the unit it came in either
        (9, 7.0, "psi", 12.0, None),  # nine chambers: phi1..phi9, one digit each, and a tenth never shown
    ],
)
def test_a_report_on_an_actuator_logged_in_psi_or_a_single_bender_in_kpa(tmp_path, n, link_mm, unit, top, coefficients):
    """Issue 31: the first two failed, the first in notebook 03 (a pressure grid past the top), the second in notebook
    07 (the default 100 mm mount); the gripper page now takes the smallest gap at which the fingers do not meet.
    3 and 9 chambers, in bar to 1.037 and in psi to 12, run every notebook too."""
    angles, geometry = _actuator(tmp_path / "data", n, link_mm, unit, top, coefficients)
    out = tmp_path / "report"
    result = _dak(["dak", "report", "--angles", str(angles), "--geometry", str(geometry), "--out", str(out),
                   "--jobs", "2"], tmp_path)  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    gripper = _visible_text(out / "html" / "07-gripper.html")
    if n == 1:
        assert "At 100 mm the fingers meet or cross; this report mounts them 120 mm apart" in gripper
        assert (out / "tables" / "gripper_opening.csv").exists()
    assert f"phi{n + 1}" not in _visible_text(out / "html" / "02-regression.html")  # no chamber it does not have
    if unit != "bar":  # the unit the data came in: the coefficients per it, and every table's pressures in it too
        shown = {"kpa": "kPa", "psi": "psi"}[unit]
        assert f"coefficients per {shown}" in _visible_text(out / "html" / "02-regression.html")
        per_unit = pd.read_csv(out / "tables" / f"table3_per_{unit}.csv")
        assert len(per_unit) == 2 * n
        shapes = pd.read_csv(out / "tables" / "shapes.csv")
        assert list(shapes.columns[:2]) == ["pressure_bar", f"pressure_{unit}"]
        assert shapes[f"pressure_{unit}"].max() == pytest.approx(top)
    # notebook 11 shows the example sweep when the angles have no branch column, and the index says so
    assert "The example sweep (synthetic, not this actuator), two branches" in _visible_text(out / "index.html")


def _fitted(tmp_path: Path, order: str = "auto") -> tuple[Path, Path, Path]:
    """The example's angles and geometry, and the model ``dak fit --order ORDER`` writes on them."""
    angles, geometry = ROOT / "data" / "examples" / "angles_long.csv", ROOT / "data" / "examples" / "geometry.json"
    model = tmp_path / "model.json"
    fitted = _dak(
        ["dak", "fit", str(angles), "--geometry", str(geometry), "--order", order, "-o", str(model)], tmp_path
    )
    assert fitted.returncode == 0, fitted.stderr
    return angles, geometry, model


def test_a_report_refuses_a_model_of_other_links_or_other_angles_with_one_line_and_makes_nothing(tmp_path):
    angles, geometry, model = _fitted(tmp_path)
    other_geometry = tmp_path / "longer.json"
    other_geometry.write_text(json.dumps(json.loads(geometry.read_text()) | {"lengths_mm": [11, 10, 10, 10, 12]}))
    other_angles = tmp_path / "angles.csv"
    other_angles.write_text(angles.read_text().replace("0.18", "0.19", 1))
    for given, fragment in (
        (["--angles", str(angles), "--geometry", str(other_geometry)], "the model's links are [10.0, 10.0"),
        (["--angles", str(other_angles), "--geometry", str(geometry)], "the model was fitted on angles_long.csv"),
    ):
        out = tmp_path / "report"
        result = _dak(["dak", "report", *given, "--model", str(model), "--out", str(out)], tmp_path)
        assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "model.json" in result.stderr and fragment in result.stderr, result.stderr
        assert not out.exists()


@pytest.mark.slow
@pytest.mark.xdist_group("cli_report")
def test_a_report_on_the_users_own_model_uses_its_orders(tmp_path):
    """Issue 31: the report refitted M2 and ignored the model fitted with --order auto; it now uses that model."""
    angles, geometry, model = _fitted(tmp_path, "1")  # first order everywhere: not M2
    out = tmp_path / "report"
    result = _dak(["dak", "report", "--angles", str(angles), "--geometry", str(geometry), "--model", str(model),
                   "--out", str(out), "--jobs", "2"], tmp_path)  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    for page in ("03-kinematics", "04-validation", "07-gripper"):
        assert "the model: your model model.json (orders [1, 1, 1, 1, 1])" in _visible_text(
            out / "html" / f"{page}.html"
        )
    import numpy as np

    from dak.core.modelfile import load_model

    shapes = pd.read_csv(out / "tables" / "shapes.csv")  # notebook 03's joints: the given model's, not M2's
    row = shapes.iloc[-1]
    joints = load_model(model).shape(float(row["pressure_bar"]))
    np.testing.assert_allclose(joints[int(row["joint"])], [row["x_mm"], row["y_mm"]], atol=1e-6)


@pytest.mark.slow
@pytest.mark.xdist_group("cli_report")
def test_a_report_on_a_sweeps_own_model_with_branches(tmp_path):
    """A model with two branches (a sweep's, --order auto): every page runs, and each says which model it used."""
    from dak.examples.sweep import sweep_angles

    angles, geometry = tmp_path / "angles.csv", ROOT / "data" / "examples" / "geometry.json"
    sweep_angles(3).to_csv(angles, index=False)
    model = tmp_path / "model.json"
    fitted = _dak(
        ["dak", "fit", str(angles), "--geometry", str(geometry), "--order", "auto", "-o", str(model)], tmp_path
    )
    assert fitted.returncode == 0, fitted.stderr
    out = tmp_path / "report"
    result = _dak(["dak", "report", "--angles", str(angles), "--geometry", str(geometry), "--model", str(model),
                   "--out", str(out), "--jobs", "2"], tmp_path)  # fmt: skip
    assert result.returncode == 0, result.stderr[-3000:]
    assert "branches inflate, deflate" in _visible_text(out / "html" / "05-uncertainty.html")
