"""Fail if a notebook is committed with outputs or execution counts (the build renders them).

Usage: ``python .ci/check_notebook_outputs.py notebooks/*.ipynb`` (pre-commit passes the changed files).
"""

import json
import sys


def main(paths: list[str]) -> int:
    bad = []
    for path in paths:
        with open(path, encoding="utf-8") as stream:
            nb = json.load(stream)
        if any(c["cell_type"] == "code" and (c.get("outputs") or c.get("execution_count")) for c in nb["cells"]):
            bad.append(path)
    for path in bad:
        print(f"{path}: committed with outputs; clear them (Edit > Clear Outputs of All Cells)", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
