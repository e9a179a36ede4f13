"""The app's kernels: a bound on how many run, pre-started ones kept from the culler, refusal with a clear page.

Voila starts one kernel per page view. :class:`AppKernelManager` is the kernel manager Voila is given
(``VoilaConfiguration.multi_kernel_manager_class``); Voila's pool of pre-started kernels
(``preheat_kernel``) is built on top of it by ``voila.voila_kernel_manager.voila_kernel_manager_factory``,
which subclasses it. It adds three things:

- **A bound.** At most ``max_kernels`` kernels run, the pre-started ones included. A page view beyond it is
  refused with HTTP 503 and a page that says so (the server and the other pages go on); a pre-started
  kernel waits for a free place instead.
- **The pool kept, and a page's kernel kept until the page connects.** The culler (``cull_idle_timeout``) shuts
  down kernels that are idle and have no page connected; a pre-started kernel is both until a page takes it, so
  the pool's kernels are left alone. A kernel handed to a page (pre-started or started for it) has no page
  connected either until the page, sent to the browser, opens its websocket: on a busy server that takes longer
  than a cull interval, and jupyter_server counted the idle time of a pre-started kernel from when it was
  pre-started, so a class arriving minutes after the server started lost its kernels before their pages
  connected. A pre-started kernel's idle time now starts when a page takes it, and a kernel no page has
  connected to yet is not culled before :data:`HANDOVER_GRACE_S` (a page that never connects, its tab closed
  while loading, frees its kernel then).
- **Only ready kernels offered.** A page takes a pre-started kernel only once it has finished running the
  page; one still starting is not waited for (a new kernel is started, or the page is refused).

This module imports Voila's and jupyter_server's classes only when the server starts it, never in a page.
"""

from __future__ import annotations

import asyncio
import re
from typing import Any

from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager
from traitlets import Int

#: the environment variable Voila sets for a kernel it starts for its pool (``voila.utils.ENV_VARIABLE``)
PREHEAT_ENV = "VOILA_PREHEAT"
#: how often (s) a pre-started kernel waiting for a free place looks again
WAIT_S = 1.0
#: a kernel no page has connected to yet is culled only once idle this long (s), or the cull time if longer
HANDOVER_GRACE_S = 600.0
#: jupyter_server's log line for a kernel it culls ("Culling 'idle' kernel ...", "Culling 'dead' kernel ...")
CULL_LINE = re.compile(r"Culling '[^']*' (?:dead )?kernel")


def culled(log_text: str) -> int:
    """How many kernels the server's log says were culled."""
    return len(CULL_LINE.findall(log_text))


class AppKernelManager(AsyncMappingKernelManager):
    """jupyter_server's kernel manager with a bound on the kernels, and the pool's kernels kept from the culler."""

    max_kernels = Int(
        12,
        config=True,
        help="The most kernels that run at once, pre-started ones included: a page view beyond it is refused (503).",
    )

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Voila's pool subclasses this manager: let its pages take only pre-started kernels that are ready."""
        super().__init_subclass__(**kwargs)
        if hasattr(cls, "_pools") or "get_pool_size" in cls.__dict__:

            def get_pool_size(self: Any, notebook_name: str) -> int:
                pool = getattr(self, "_pools", {}).get(notebook_name, [])
                pool.sort(key=lambda task: not _ready(task))  # the ready first: Voila takes the pool's first entry
                return sum(_ready(task) for task in pool)

            cls.get_pool_size = get_pool_size  # type: ignore[method-assign]
        if "get_rendered_notebook" in cls.__dict__:
            taking = cls.get_rendered_notebook

            async def get_rendered_notebook(self: Any, *args: Any, **kwargs: Any) -> Any:
                task, cache, kernel_id = await taking(self, *args, **kwargs)
                self.handed_over(kernel_id)
                return task, cache, kernel_id

            cls.get_rendered_notebook = get_rendered_notebook  # type: ignore[method-assign]

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._starting = 0  # kernels asked for and not yet in the manager: a burst of page views counts them
        self._connected: set[str] = set()  # kernels a page has connected to (notify_connect)

    def _in_use(self) -> int:
        return len(self.list_kernel_ids()) + self._starting

    def pool_kernel_ids(self) -> set[str]:
        """The pre-started kernels no page has taken yet (none without Voila's pool)."""
        pools = getattr(self, "_pools", {})
        return {task.result()["kernel_id"] for pool in pools.values() for task in pool if _ready(task)}

    async def start_kernel(self, *args: Any, **kwargs: Any) -> str:
        """Start a kernel within the bound: a page view at the bound is refused, a pre-started kernel waits."""
        from tornado.web import HTTPError

        preheat = (kwargs.get("env") or {}).get(PREHEAT_ENV) == "True"
        while self._in_use() >= self.max_kernels:
            if not preheat:
                self.log.warning("Refused a page: %d kernels run, the most this server allows", self._in_use())
                raise HTTPError(
                    503,
                    f"{self._in_use()} pages are open, the most this server runs at once ({self.max_kernels}). "
                    "Close a page you no longer use, or try again in a minute: a closed page frees its place.",
                    reason="The app is full",
                )
            await asyncio.sleep(WAIT_S)
        self._starting += 1
        try:
            return await super().start_kernel(*args, **kwargs)
        finally:
            self._starting -= 1

    def notify_connect(self, kernel_id: str) -> None:
        """A page connected to the kernel (jupyter_server calls this as its websocket opens): it has had its page."""
        super().notify_connect(kernel_id)
        self._connected.add(kernel_id)

    def handed_over(self, kernel_id: str) -> None:
        """A pre-started kernel taken by a page: its idle time starts now, not when it was pre-started."""
        from jupyter_server._tz import utcnow

        kernel = self._kernels.get(kernel_id)
        if kernel is not None:
            kernel.last_activity = utcnow()

    async def cull_kernel_if_idle(self, kernel_id: str) -> None:
        """Cull as jupyter_server does (idle, no page connected), but never a pre-started kernel still waiting, one
        still starting, or one no page has connected to yet within :data:`HANDOVER_GRACE_S` of its last activity."""
        from jupyter_server._tz import utcnow

        if kernel_id in self.pool_kernel_ids():
            return
        kernel = self._kernels.get(kernel_id)
        if kernel is None or getattr(kernel, "last_activity", None) is None:
            return  # gone, or still starting: jupyter_server's check would raise on it
        self._connected &= set(self._kernels)
        if kernel_id not in self._connected:
            idle_s = (utcnow() - kernel.last_activity).total_seconds()
            if idle_s < max(HANDOVER_GRACE_S, float(self.cull_idle_timeout)):
                return
        await super().cull_kernel_if_idle(kernel_id)


def _ready(task: asyncio.Future) -> bool:
    """A pool entry whose kernel has started and run its page."""
    return task.done() and not task.cancelled() and task.exception() is None
