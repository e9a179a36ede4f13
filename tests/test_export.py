"""``dak export``: the C99 header, compiled with the system compiler, against the Python model.

Each header is compiled with ``cc -std=c99 -O2 -Wall -Wextra -Werror -pedantic``, in double and with
``-DDAK_REAL=float``, into a small driver that reads numbers on standard input and prints the
header's results with 17 significant digits. Without a C compiler these tests skip (``.ci/run``
installs gcc).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest
from cli_run import run

import dak
from dak.core.modelfile import SCHEMA_VERSION, save_model
from dak.export import c_header, export_c
from dak.io.config import ROOT
from dak.synthetic import default_coefficients, make_angles, make_geometry

CC = shutil.which("cc") or shutil.which("gcc")
CFLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"]
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler on this machine (apt-get install gcc)")

DRIVER = r"""
#include <stdio.h>
#include "model.h"

/* s: shape, a: angles, q: relative angles, o: opening, i: inverse; one number per line in, one line out */
int main(int argc, char **argv)
{
    double v;
    char mode = argc > 1 ? argv[1][0] : 's';
    while (scanf("%lf", &v) == 1) {
        DAK_REAL x[DAK_N_LINKS + 1], y[DAK_N_LINKS + 1], out = -12345;
        int status = 0, n = DAK_N_LINKS + 1;
        for (int i = 0; i < n; ++i) x[i] = y[i] = -12345;
        if (mode == 's') status = dak_shape((DAK_REAL)v, x, y);
        if (mode == 'a') { status = dak_angles((DAK_REAL)v, x); n = DAK_N_LINKS; }
        if (mode == 'q') { status = dak_relative_angles((DAK_REAL)v, x); n = DAK_N_LINKS; }
#ifdef DAK_OPENING_MIN_MM
        if (mode == 'o') { status = dak_opening((DAK_REAL)v, &out); n = 0; }
        if (mode == 'i') { status = dak_pressure_for_opening((DAK_REAL)v, &out); n = 0; }
#endif
        printf("%d %.17g", status, (double)out);
        for (int i = 0; i < n; ++i) printf(" %.17g %.17g", (double)x[i], (double)y[i]);
        printf("\n");
    }
    return 0;
}
"""


def compile_driver(header: Path, folder: Path, single: bool = False) -> Path:
    """The driver compiled against ``header``, in double or (``single``) float."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(header, folder / "model.h")
    (folder / "driver.c").write_text(DRIVER)
    exe = folder / ("driver_float" if single else "driver")
    flags = [*CFLAGS, "-DDAK_REAL=float"] if single else CFLAGS
    subprocess.run([CC, *flags, str(folder / "driver.c"), "-o", str(exe), "-lm"], check=True, capture_output=True)
    return exe


def call(exe: Path, mode: str, values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run the driver: status codes, the scalar output, and the array outputs ``(M, n, 2)``."""
    text = "\n".join(repr(float(v)) for v in np.ravel(values)) + "\n"
    lines = subprocess.run([str(exe), mode], input=text, capture_output=True, text=True, check=True).stdout.splitlines()
    rows = [np.array(line.split(), dtype=float) for line in lines]
    status = np.array([r[0] for r in rows], dtype=int)
    scalar = np.array([r[1] for r in rows])
    arrays = np.array([r[2:].reshape(-1, 2) for r in rows])
    return status, scalar, arrays


@pytest.fixture(scope="module")
def paper_header(tmp_path_factory, model_m2):
    folder = tmp_path_factory.mktemp("paper")
    path = save_model(model_m2, folder / "model.json")
    header = export_c(dak.load_model(path), folder / "dak_model.h", gripper_base_gap_mm=100.0, model_file=path)
    return header, compile_driver(header, folder / "double"), compile_driver(header, folder / "float", single=True)


def test_the_header_includes_only_math_and_stdint_and_prints_coefficients_exactly(paper_header, model_m2):
    text = paper_header[0].read_text()
    assert re.findall(r"#include\s*<([^>]+)>", text) == ["math.h", "stdint.h"] and '#include "' not in text
    assert not re.search(r"\b(malloc|calloc|free|printf|FILE|static\s+(?!const|inline)\w+\s+\w+\s*=)", text)
    block = text.split("dak_coef_[DAK_N_LINKS][DAK_ORDER + 1] = {", 1)[1].split("};", 1)[0]
    printed = np.array([[float(v) for v in row.split(",")] for row in re.findall(r"\{([^{}]+)\}", block)])
    assert np.array_equal(printed[:, ::-1], model_m2.coefficient_array)  # %.17g round-trips every bit
    assert (
        "model.json (sha256 " in text
        and f"schema dak-model version {SCHEMA_VERSION}" in text
        and "0 to 1.2 bar" in text
    )


def test_shape_angles_and_opening_match_python_over_10001_pressures(paper_header, model_m2):
    _, double, single = paper_header
    p = np.linspace(*model_m2.pressure_range_bar, 10_001)
    status, _, joints = call(double, "s", p)
    assert (status == 0).all()
    np.testing.assert_allclose(joints, model_m2.shape(p), rtol=0, atol=1e-9)
    _, _, joints_f = call(single, "s", p)
    np.testing.assert_allclose(joints_f, model_m2.shape(p), rtol=0, atol=1e-3)
    _, _, phi = call(double, "a", p[::100])
    np.testing.assert_allclose(phi.reshape(len(p[::100]), -1)[:, ::2], model_m2.angles(p[::100]), rtol=0, atol=1e-9)
    _, _, q = call(double, "q", p[::100])
    np.testing.assert_allclose(q.reshape(len(p[::100]), -1)[:, ::2], model_m2.relative_angles(p[::100]), atol=1e-9)
    status, gap, _ = call(double, "o", p)
    np.testing.assert_allclose(gap, dak.Gripper(model_m2).opening(p).tip_gap_mm, rtol=0, atol=1e-9)


def test_the_inverse_round_trips_within_1e_9_bar(paper_header, model_m2):
    _, double, single = paper_header
    p = np.linspace(*model_m2.pressure_range_bar, 10_001)
    widths = dak.Gripper(model_m2).opening(p).tip_gap_mm
    status, back, _ = call(double, "i", widths)
    assert (status == 0).all()
    np.testing.assert_allclose(back, p, rtol=0, atol=1e-9)
    assert back.min() >= 0.0 and back.max() <= 1.2
    _, back_f, _ = call(single, "i", widths[::50])
    np.testing.assert_allclose(back_f, p[::50], rtol=0, atol=1e-3)


def test_return_codes(paper_header, model_m2):
    _, double, _ = paper_header
    status, out, joints = call(double, "s", [float("nan"), -0.1, 1.3])
    assert list(status) == [-1, 1, 1]
    assert (joints[0] == -12345).all()  # NaN: outputs untouched
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        np.testing.assert_allclose(joints[1:], model_m2.shape(np.array([-0.1, 1.3])), atol=1e-9)  # still evaluated
    lo, hi = dak.Gripper(model_m2).reachable_range_mm()
    status, out, _ = call(double, "i", [float("nan"), lo - 0.01, hi + 0.01, (lo + hi) / 2])
    assert list(status) == [-1, 2, 2, 0] and (out[:3] == -12345).all()


def _synthetic(tmp_path: Path, n: int, order: int | str) -> Path:
    angles = make_angles(default_coefficients(n), noise_sd_deg=0.3, trials=2, seed=n)
    angles_csv, geometry_json = tmp_path / "angles.csv", tmp_path / "geometry.json"
    angles.to_csv(angles_csv, index=False)
    geometry_json.write_text(json.dumps(make_geometry(n, 9.0, (2.0, 3.0)).to_dict()))
    model_json = tmp_path / "model.json"
    assert run("fit", angles_csv, "--geometry", geometry_json, "--order", order, "-o", model_json).returncode == 0
    return model_json


@pytest.mark.parametrize(("n", "order"), [(1, "1"), (7, "auto"), (7, "3"), (12, "2"), (12, "auto")])
def test_every_size_and_order_through_fit_and_export(tmp_path, n, order):
    model_json = _synthetic(tmp_path, n, order)
    header = tmp_path / "model.h"
    assert run("export", model_json, "--lang", "c", "-o", header).returncode == 0
    model = dak.load_model(model_json)
    exe = compile_driver(header, tmp_path / "build")
    p = np.linspace(*model.pressure_range_bar, 1001)
    status, _, joints = call(exe, "s", p)
    assert (status == 0).all() and joints.shape == (1001, n + 1, 2)
    np.testing.assert_allclose(joints, model.shape(p), rtol=0, atol=1e-9)
    if order == "auto":
        assert len(set(model.orders)) >= 1 and max(model.orders) <= 3


def test_prefix_renames_every_c_name(tmp_path, model_m2):
    text = c_header(model_m2, 100.0, prefix="finger", header_name="finger.h")
    assert "finger_shape(" in text and "FINGER_N_LINKS" in text and "finger_pressure_for_opening(" in text
    assert not re.search(r"\bdak_|\bDAK_", text)
    header = tmp_path / "finger.h"
    header.write_text(text)
    source = tmp_path / "use.c"
    source.write_text(
        '#include "finger.h"\nint main(void) { double x[FINGER_N_LINKS + 1], y[FINGER_N_LINKS + 1];\n'
        "  return finger_shape(0.5, x, y); }\n"
    )
    subprocess.run([CC, *CFLAGS, str(source), "-o", str(tmp_path / "use"), "-lm"], check=True, capture_output=True)
    assert subprocess.run([str(tmp_path / "use")]).returncode == 0


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--lang", "rust"], "invalid choice: 'rust'"),
        (["--lang", "c", "--gripper-base-gap-mm", "50"], "fingers meet or cross: a base gap of 97 mm or more keeps"),
        (["--lang", "c", "--gripper-base-gap-mm", "100", "--pad-thickness-mm", "-1"], "must be >= 0"),
        (["--lang", "c", "--prefix", "2x"], "is not a C identifier"),
    ],
)
def test_bad_export_requests_write_nothing(tmp_path, model_m2, args, fragment):
    path = save_model(model_m2, tmp_path / "m.json")
    out = tmp_path / "m.h"
    result = run("export", path, *args, "-o", out)
    assert result.returncode == 2 and fragment in result.stderr and "Traceback" not in result.stderr
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["m.json"]


def test_a_model_file_of_an_unknown_version_is_refused(tmp_path, model_m2):
    path = save_model(model_m2, tmp_path / "m.json")
    doc = json.loads(path.read_text())
    doc["schema_version"] = 7
    path.write_text(json.dumps(doc))
    result = run("export", path, "--lang", "c", "-o", tmp_path / "m.h")
    assert result.returncode == 2 and "unknown model schema version 7" in result.stderr
    assert not (tmp_path / "m.h").exists()


@pytest.mark.slow  # over 4 s of CPU: make test stays within its two minutes; CI runs it
def test_the_controller_example_builds_and_runs(tmp_path):
    make = shutil.which("make")
    if make is None:
        pytest.skip("no make on this machine")
    dak_cli = Path(shutil.which("dak") or ROOT / ".venv" / "bin" / "dak")
    result = subprocess.run(
        [
            make,
            "-s",
            "-C",
            str(ROOT / "examples" / "controller"),
            f"OUT={tmp_path}",
            f"DAK={dak_cli}",
            f"CC={CC}",
            "run",
        ],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr + result.stdout
    assert "opening" in result.stdout and "command" in result.stdout
    assert (tmp_path / "dak_model.h").exists() and not list((ROOT / "examples" / "controller").glob("*.o"))


@pytest.mark.slow  # over 4 s of CPU: make test stays within its two minutes; CI runs it
def test_the_shape_only_example_builds_and_runs_against_a_header_without_a_gripper(tmp_path):
    """Issue 40: a finger without a gripper exports a header without dak_opening, which controller.c needs;
    shape_loop.c is its loop, and dak export names the example that fits the header it wrote."""
    make = shutil.which("make")
    if make is None:
        pytest.skip("no make on this machine")
    dak_cli = Path(shutil.which("dak") or ROOT / ".venv" / "bin" / "dak")
    args = [make, "-s", "-C", str(ROOT / "examples" / "controller"), f"OUT={tmp_path}", f"DAK={dak_cli}", f"CC={CC}"]
    result = subprocess.run([*args, "run-shape"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr + result.stdout
    header = (tmp_path / "dak_shape.h").read_text()
    assert "dak_opening" not in header and "dak_shape(" in header
    assert "shape_loop.c fits it" in result.stderr and "tip (" in result.stdout
    last = result.stdout.strip().splitlines()[-1]  # the tip at the top of the ramp, as dak shape gives it
    x_mm, y_mm = (float(v) for v in last.split("tip (")[1].split(")")[0].split(","))
    pressure = float(last.split("pressure ")[1].split()[0])
    shaped = subprocess.run(
        [str(dak_cli), "shape", str(tmp_path / "model.json"), "--pressure", f"{pressure:.4f}"],
        capture_output=True,
        text=True,
    )
    tip = shaped.stdout.strip().splitlines()[-1].split(",")
    assert abs(float(tip[2]) - x_mm) < 0.05 and abs(float(tip[3]) - y_mm) < 0.05  # the printed pressure's 4 places


BRANCH_DRIVER = r"""
#include <stdio.h>
#include "model.h"

/* per line in: branch pressure; out: status x_N y_N status gap status p(gap) */
int main(void)
{
    int branch;
    double p;
    while (scanf("%d %lf", &branch, &p) == 2) {
        DAK_REAL x[DAK_N_LINKS + 1] = {0}, y[DAK_N_LINKS + 1] = {0}, gap = 0, back = 0;
        int s = dak_shape((DAK_REAL)p, branch, x, y);
        int o = dak_opening((DAK_REAL)p, branch, &gap);
        int i = dak_pressure_for_opening(gap, branch, &back);
        printf("%d %.17g %.17g %d %.17g %d %.17g\n", s, (double)x[DAK_N_LINKS], (double)y[DAK_N_LINKS], o, (double)gap,
               i, (double)back);
    }
    return 0;
}
"""


def test_the_format_pages_show_what_a_model_with_branches_writes(tmp_path):
    """docs/formats/c-header.md's signatures and model.md's keys, shown by hand, are the header's and the file's."""
    from dak.examples.sweep import sweep_angles
    from dak.stats.hysteresis import fit_branches

    geometry = dak.load_geometry(ROOT / "data" / "examples" / "geometry.json")
    path = save_model(fit_branches(sweep_angles(4), geometry, 2), tmp_path / "model.json")
    header = export_c(dak.load_model(path), tmp_path / "model.h", gripper_base_gap_mm=100.0, model_file=path)
    text = " ".join(header.read_text().split())
    page = (ROOT / "docs" / "formats" / "c-header.md").read_text()
    (shown,) = re.findall(r"```c\n(.*?)```", page, re.S)
    for line in shown.strip().splitlines():
        assert line.rstrip(";").strip() in text, line
    raw = json.loads(path.read_text())
    model_page = (ROOT / "docs" / "formats" / "model.md").read_text()
    for key in re.findall(r'^"(\w+)":', model_page, re.M):
        assert key in raw, key
    assert raw["default_branch"] == "inflate" and [b["name"] for b in raw["branches"]] == ["deflate"]
    assert {"name", "pressure_range_bar", "angles"} <= set(raw["branches"][0])


@pytest.mark.parametrize("single", [False, True])
def test_a_model_with_branches_exports_a_branch_argument_that_matches_python(tmp_path, single):
    from dak.examples.sweep import sweep_angles
    from dak.stats.hysteresis import fit_branches

    geometry = dak.load_geometry(ROOT / "data" / "examples" / "geometry.json")
    model = fit_branches(sweep_angles(4), geometry, 2)
    path = save_model(model, tmp_path / "model.json")
    header = export_c(dak.load_model(path), tmp_path / "model.h", gripper_base_gap_mm=100.0, model_file=path)
    text = header.read_text()
    assert "#define DAK_BRANCH_INFLATE 0" in text and "#define DAK_BRANCH_DEFLATE 1" in text
    (tmp_path / "driver.c").write_text(BRANCH_DRIVER)
    flags = [*CFLAGS, "-DDAK_REAL=float"] if single else CFLAGS
    subprocess.run([CC, *flags, str(tmp_path / "driver.c"), "-o", str(tmp_path / "drv"), "-lm"], check=True)
    pressures = np.linspace(0.05, 0.95, 37)
    lines = [f"{b} {float(p)!r}" for b in (0, 1) for p in pressures] + ["7 0.5"]
    out = subprocess.run([str(tmp_path / "drv")], input="\n".join(lines) + "\n", capture_output=True, text=True)
    rows = np.array([line.split() for line in out.stdout.splitlines()], dtype=float)
    assert rows[-1, 0] == -2 and rows[-1, 3] == -2 and rows[-1, 5] == -2  # an unknown branch touches nothing
    gripper = dak.Gripper(model, base_gap_mm=100.0)
    tol = 2e-3 if single else 1e-9
    for k, name in enumerate(("inflate", "deflate")):
        block = rows[k * len(pressures) : (k + 1) * len(pressures)]
        assert (block[:, [0, 3, 5]] == 0).all()
        np.testing.assert_allclose(block[:, 1:3], model.shape(pressures, branch=name)[:, -1], atol=tol)
        np.testing.assert_allclose(block[:, 4], gripper.opening(pressures, branch=name).tip_gap_mm, atol=tol)
        np.testing.assert_allclose(block[:, 6], pressures, atol=1e-4 if single else 1e-9)
