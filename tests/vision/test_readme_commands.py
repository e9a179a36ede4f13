"""The documentation's photograph commands (docs/guide/photographs.md), exactly as printed, in a folder where its relative paths hold."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from dak.io.config import DATA_DIR, ROOT


def _commands(section: str) -> list[str]:
    readme = (ROOT / "docs" / "guide" / "photographs.md").read_text()
    body = readme.split(section, 1)[1]
    block = re.search(r"```sh\n(.*?)```", body, flags=re.S).group(1)
    return [line.strip() for line in block.replace("\\\n", " ").splitlines() if line.strip().startswith("dak ")]


@pytest.mark.slow
def test_the_readme_photograph_commands_run_as_printed(tmp_path):
    (tmp_path / "data").symlink_to(DATA_DIR, target_is_directory=True)
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    commands = _commands("# Photographs and references")
    assert [c.split()[1] for c in commands] == ["detect", "measure", "calibrate-camera", "measure"]
    for command in commands:
        done = subprocess.run(["bash", "-c", command], cwd=tmp_path, env=env, capture_output=True, text=True)
        assert done.returncode == 0, (command, done.stderr)
        assert "Traceback" not in done.stderr
    assert len(pd.read_csv(tmp_path / "markers.csv")) == 3 * 5  # the lens photographs, A1..A5 each
    assert len(list((tmp_path / "overlays").glob("*.png"))) == 4
    assert pd.read_csv(tmp_path / "quality.csv")["reference"].eq("checkerboard").all()
    assert (tmp_path / "CAMERA.json").exists()
