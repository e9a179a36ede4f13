"""Executing one notebook in a fresh, encrypted, quiet kernel (papermill), with its parameters injected."""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path
from typing import Any

from dak.io.config import HEADLESS_ENV

KERNEL_NAME = "python3"
CELL_TIMEOUT_S = 600


def quiet_kernel_manager(stderr: Any = None) -> type:
    """nbclient's kernel manager with CurveZMQ transport encryption, and the kernel's stderr sent to ``stderr``.

    Without encryption every kernel warns "Kernel is running over TCP without encryption"; the
    warning names the two remedies, IPC transport or manager-provisioned CurveZMQ keys. This takes
    the second (``transport_encryption="auto"``: keys whenever the kernelspec declares support, as
    ipykernel's does), so the kernels stay on loopback TCP, encrypted. ``stderr`` (a file) receives
    the kernel's own log lines (e.g. its note on the interrupt that precedes every shutdown), so
    that a build prints one line per notebook; :func:`execute_notebook` shows them if the notebook fails.
    """
    from jupyter_client import AsyncKernelManager
    from traitlets import default

    class QuietKernelManager(AsyncKernelManager):
        @default("transport_encryption")
        def _default_transport_encryption(self) -> str:
            return "auto"

        async def start_kernel(self, **kw: Any) -> None:
            if stderr is not None:
                kw.setdefault("stderr", stderr)
            await super().start_kernel(**kw)

    return QuietKernelManager


def execute_notebook(path: Path, parameters: dict[str, Any] | None = None, timeout: int = CELL_TIMEOUT_S) -> Any:
    """Execute one notebook with papermill in a fresh ``python3`` kernel, from its own folder.

    ``parameters`` override the cell tagged ``parameters`` (papermill injects a cell after it);
    names the notebook does not declare are not injected. The kernel runs with
    ``DAK_HEADLESS=1`` (no live widgets; see :func:`dak.io.config.is_headless`) and talks to
    this process over CurveZMQ-encrypted sockets (:func:`quiet_kernel_manager`).

    Returns
    -------
    nbformat.NotebookNode
        The executed notebook (nothing is written to disk).
    """
    import nbformat

    nb = nbformat.read(path, as_version=4)
    declared = _declared_parameters(nb)
    given = {k: v for k, v in (parameters or {}).items() if k in declared}
    previous = os.environ.get(HEADLESS_ENV)
    os.environ[HEADLESS_ENV] = "1"  # inherited by the kernel papermill starts
    try:
        for _ in range(KERNEL_START_ATTEMPTS - 1):
            try:
                return _execute_once(nb, path, given, timeout)
            except _KernelStartFailed:
                continue  # a fresh kernel, on fresh ports
        try:
            return _execute_once(nb, path, given, timeout)
        except _KernelStartFailed as failed:
            raise failed.error from None
    finally:
        if previous is None:
            os.environ.pop(HEADLESS_ENV, None)
        else:
            os.environ[HEADLESS_ENV] = previous


#: a kernel that dies before its first reply is started again, this many times in all: two kernels starting at
#: once can be given the same free port (jupyter_client chooses ports, releases them, and the kernel binds them
#: later; jupyter/jupyter_client#154, nteract/papermill#511), which fails the start, never a cell
KERNEL_START_ATTEMPTS = 3


class _KernelStartFailed(Exception):
    def __init__(self, error: BaseException) -> None:
        self.error = error


def _execute_once(nb: Any, path: Path, given: dict[str, Any], timeout: int) -> Any:
    import copy

    import nbformat
    import papermill

    kernel_log = tempfile.TemporaryFile(mode="w+", encoding="utf-8")
    scratch = tempfile.TemporaryDirectory(prefix="dak-report-")
    partial = Path(scratch.name) / path.name  # papermill writes the notebook here when a cell fails
    try:
        executed = papermill.execute_notebook(
            copy.deepcopy(nb),
            str(partial),
            parameters=given,
            kernel_name=KERNEL_NAME,
            cwd=str(path.parent),
            progress_bar=False,
            request_save_on_cell_execute=False,
            execution_timeout=timeout,
            record_timing=False,
            kernel_manager_class=quiet_kernel_manager(kernel_log),
        )
    except Exception as exc:
        kernel_log.seek(0)
        tail = kernel_log.read().strip()[-2000:]
        if partial.exists():  # the cells run so far, the failing one with its traceback, marked by papermill
            exc.notebook = _stable_ids(nbformat.read(partial, as_version=4))
            raise
        if tail:  # a kernel that died; a failing cell shows its own traceback
            exc.add_note(f"kernel log:\n{tail}")
        if "Kernel died before replying to kernel_info" in str(exc) or "Address already in use" in tail:
            raise _KernelStartFailed(exc) from None
        raise
    finally:
        kernel_log.close()
        scratch.cleanup()
    return _stable_ids(executed)


def _stable_ids(nb: Any) -> Any:
    """Fixed ids for the cells papermill adds (it draws random ones) and no scratch path in the metadata.

    So that the HTML of a notebook is the same bytes from build to build.
    """
    seen: dict[str, int] = {}
    for cell in nb.cells:
        for tag in ("injected-parameters", "papermill-error-cell-tag"):
            if tag in cell.get("metadata", {}).get("tags", []):
                seen[tag] = seen.get(tag, 0) + 1
                cell.id = tag if seen[tag] == 1 else f"{tag}-{seen[tag]}"
    record = nb.metadata.get("papermill", {})
    for key in ("input_path", "output_path"):
        record.pop(key, None)
    return nb


def _declared_parameters(nb: Any) -> set[str]:
    """Names assigned in the notebook's cell tagged ``parameters``."""
    for cell in nb.cells:
        if "parameters" in cell.get("metadata", {}).get("tags", []):
            return set(re.findall(r"^([A-Za-z_]\w*)\s*=", cell.source, flags=re.M))
    return set()
