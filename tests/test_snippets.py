"""Every ``sh`` and ``python`` block of the README and the user guide, run as printed (issue 31).

The pages are read in the order a reader meets them: the README, then ``docs/guide`` in its table of contents.
Their blocks run one after another in one fresh copy of the tree, so a block may use what an earlier one wrote
(``model.json`` from the README's ``dak fit``), as it would for a reader following the pages. A shell block runs
command by command in ``bash`` with the project's ``.venv/bin`` first on the path; a page's Python blocks share one
interpreter, in order. Left out, and named in :data:`LEFT_OUT`: what starts a server or an editor, and the two
``make`` targets CI runs itself.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "guide"
#: commands not run, by how they start, with the reason
LEFT_OUT = {
    "make app": "starts a server",
    ".venv/bin/python -m dak.app": "starts a server",
    ".venv/bin/jupyter lab": "starts an editor",
    "make report": "run by .ci/run itself (before make docs)",
    "make test": "the command that runs this test",
}
BLOCK = re.compile(r"^```(sh|python)[^\n]*\n(.*?)^```", re.M | re.S)
#: the copy leaves out what a build or a run writes
IGNORED = shutil.ignore_patterns(".venv", ".git", "__pycache__", "*.egg-info", "_build", ".pytest_cache", "html")


def pages() -> list[Path]:
    """The README, then the user guide's pages in the order of its table of contents."""
    toc = re.search(r"```\{toctree\}(.*?)```", (GUIDE / "index.md").read_text(), re.S).group(1)
    names = [line.strip() for line in toc.splitlines() if line.strip() and not line.strip().startswith(":")]
    return [ROOT / "README.md", *(GUIDE / f"{name}.md" for name in names)]


def blocks(page: Path) -> list[tuple[str, str]]:
    """``(language, text)`` of each ``sh`` and ``python`` block of a page, in order."""
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer(page.read_text())]


def commands(text: str) -> list[str]:
    """A shell block's commands: lines joined where they end in a backslash, comments and blank lines left out."""
    joined = re.sub(r"\\\n\s*", " ", text)
    return [line for line in joined.splitlines() if line.strip() and not line.lstrip().startswith("#")]


def left_out(command: str) -> str | None:
    return next((why for start, why in LEFT_OUT.items() if command.strip().startswith(start)), None)


def test_the_pages_hold_blocks_and_every_one_left_out_is_named():
    every = [(page, lang, text) for page in pages() for lang, text in blocks(page)]
    assert len(every) >= 15
    shell = [c for _, lang, text in every if lang == "sh" for c in commands(text)]
    assert {left_out(c) for c in shell if left_out(c)} == set(LEFT_OUT.values())
    assert sum(left_out(c) is None for c in shell) >= 15  # the rest is run


@pytest.mark.slow
def test_every_command_and_snippet_runs_as_printed(tmp_path):
    tree = tmp_path / "tree"
    tracked = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True)
    if tracked.returncode == 0 and tracked.stdout:  # a clone's files, as a newcomer has them
        for name in tracked.stdout.split("\0"):
            if name and (ROOT / name).is_file():
                (tree / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(ROOT / name, tree / name)
    else:  # an unpacked source tree
        shutil.copytree(ROOT, tree, ignore=IGNORED)
    (tree / ".venv").symlink_to(Path(sys.executable).parents[1], target_is_directory=True)
    env = os.environ | {
        "PATH": f"{tree / '.venv' / 'bin'}{os.pathsep}{os.environ.get('PATH', '')}",
        "MPLBACKEND": "Agg",
    }
    ran = []
    for page in pages():
        python_blocks = []
        for lang, text in blocks(page):
            if lang == "python":
                python_blocks.append(text)
                continue
            for command in commands(text):
                if left_out(command):
                    continue
                done = subprocess.run(
                    ["bash", "-euo", "pipefail", "-c", command], cwd=tree, env=env, capture_output=True, text=True,
                    timeout=900,
                )  # fmt: skip
                assert done.returncode == 0, f"{page.name}: {command}\n{done.stderr[-2000:]}"
                ran.append(command)
        if python_blocks:
            driver = (
                "import json, sys\nspace = {}\nfor k, code in enumerate(json.load(sys.stdin), start=1):\n"
                "    try:\n        exec(compile(code, f'block {k}', 'exec'), space)\n"
                "    except Exception as exc:\n        sys.exit(f'block {k}: {type(exc).__name__}: {exc}')\n"
            )
            done = subprocess.run(
                [sys.executable, "-c", driver], input=json.dumps(python_blocks), cwd=tree, env=env,
                capture_output=True, text=True, timeout=900,
            )  # fmt: skip
            assert done.returncode == 0, f"{page.name}: {done.stderr[-2000:]}"
            ran += python_blocks
    assert len(ran) >= 20
