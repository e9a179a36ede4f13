"""Time the exported C header (``make bench``): export the paper's model, compile, run, write JSON.

Compiled with ``cc -std=c99 -O2`` twice, in double and with ``-DDAK_REAL=float``; the medians go to
``reports/benchmarks_c.json``, which ``benchmarks/summary.py`` prints beside the Python medians of the
same run.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import dak
from dak.export import export_c

HERE = Path(__file__).resolve().parent


def main(out: str) -> int:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        print("c_speed: no C compiler (apt-get install gcc); the C benchmark is skipped", file=sys.stderr)
        return 0
    model = dak.fit(dak.paper.angles(), dak.paper.geometry())
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        export_c(model, folder / "dak_model.h", gripper_base_gap_mm=100.0)
        for precision, flags in (("double", []), ("float", ["-DDAK_REAL=float"])):
            exe = folder / f"bench_{precision}"
            subprocess.run(
                [cc, "-std=c99", "-O2", *flags, f"-I{folder}", str(HERE / "c" / "bench.c"), "-o", str(exe), "-lm"],
                check=True,
            )
            results[precision] = json.loads(
                subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
            )
    results["compiler"] = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    Path(out).write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "reports/benchmarks_c.json"))
