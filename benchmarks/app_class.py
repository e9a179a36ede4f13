"""A class opening the app together: how long each page takes, what the kernels hold, and how soon they go.

``python benchmarks/app_class.py [--sessions 8] [--arrive-after 80]`` (``make bench`` runs it) serves the app
as ``python -m dak.app --class-size SESSIONS`` does (:func:`dak.app.voila_command`, the settings of
:meth:`dak.app.server.ServeSettings.for_class`), waits for the pool of pre-started kernels, times one visitor
alone, then waits ``--arrive-after`` seconds more, as a class arrives minutes after the teacher started the
server (every pooled kernel is then older than the cull time, which once lost them), and opens page 1 in
``--sessions`` browser sessions at once (headless Chromium through Playwright), timing each until its widgets
show. It then closes them, half as a browser closes a tab (Voila's ``beforeunload`` beacon shuts the kernel
down) and half as a crashed tab goes (no beacon: the culler must find the kernel), and counts the kernels
until no more run than the pool. Memory is each kernel's resident set (RSS, MB).

The figure that carries to any machine is the ratio of the last page's time to one visitor's alone, both
measured in this run (``last_over_one``). A page that does not show its widgets within 180 s is reported
(``pages_failed``, and which in ``errors``), never a reason to stop; so is a kernel culled while its page
was open (``culled_while_open``, from the server's log). It prints one line per figure and writes
``reports/app_class.json``; it asserts nothing (the limits are in the docs, the tests check behaviour).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import psutil

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))  # targets.py, beside this script
sys.path.insert(0, str(ROOT / "tests"))  # servers.py

from dak.app.kernels import culled  # noqa: E402
from dak.app.server import FIRST_PAGE, ServeSettings, voila_command  # noqa: E402

READY = ".dak-finger-paper .dak-pressure"


def _kernels(server: psutil.Process) -> list[psutil.Process]:
    out = []
    for child in server.children(recursive=True):
        try:
            if child.status() != psutil.STATUS_ZOMBIE and "ipykernel_launcher" in " ".join(child.cmdline()):
                out.append(child)
        except psutil.Error:
            pass
    return out


def _cpu_s(processes: list[psutil.Process]) -> float:
    total = 0.0
    for p in processes:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.Error:
            pass
    return total


def _browsers() -> list[psutil.Process]:
    """The Chromium processes this benchmark drives (Playwright's, under this process)."""
    out = []
    for child in psutil.Process().children(recursive=True):
        try:
            if "chrom" in child.name().lower():
                out.append(child)
        except psutil.Error:
            pass
    return out


def _rss_mb(processes: list[psutil.Process]) -> list[float]:
    sizes = []
    for p in processes:
        try:
            sizes.append(p.memory_info().rss / 2**20)
        except psutil.Error:
            pass
    return sizes


async def _class(
    url: str, n: int, chromium: str, server: psutil.Process, pool_size: int, arrive_after_s: float, log: Path
) -> dict:
    """Open page 1 in ``n`` sessions at once, time each, then close them and follow the kernels down."""
    from playwright.async_api import async_playwright

    errors: list[str] = []
    async with async_playwright() as pw:
        browser = await pw.chromium.launch(executable_path=chromium, headless=True, args=["--no-sandbox"])

        async def one(i: int):
            page = await (await browser.new_context()).new_page()
            page.on("pageerror", lambda exc: errors.append(f"session {i}: {exc}"))
            start = time.monotonic()
            try:
                await page.goto(f"{url}/voila/render/{FIRST_PAGE}", wait_until="commit", timeout=180_000)
                await page.wait_for_selector(READY, timeout=180_000)
            except Exception as exc:  # the page that failed is a result, not a reason to stop
                errors.append(f"session {i}: widgets not shown ({type(exc).__name__})")
                return float("nan"), page
            return time.monotonic() - start, page

        alone, page = await one(-1)  # one visitor, a pre-started kernel free: what a student opening it alone sees
        await page.close(run_before_unload=True)
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and len(_kernels(server)) > pool_size - 1:
            await asyncio.sleep(0.2)  # its kernel shut down by the beacon
        beacon_s = time.monotonic() - deadline + 180
        while time.monotonic() < deadline and len(_kernels(server)) < pool_size:
            await asyncio.sleep(0.5)  # the pool refilled (after its fill delay)
        await asyncio.sleep(max(8.0, arrive_after_s))  # the refill has run the page, and the class arrives
        culled_before = culled(log.read_text())
        cpu_before = _cpu_s([server]), _cpu_s(_kernels(server)), _cpu_s(_browsers())
        opened = await asyncio.gather(*(one(i) for i in range(n)))
        cpu_browsers = _cpu_s(_browsers()) - cpu_before[2]
        shown = [t for t, _ in opened if t == t]
        times = shown or [float("nan")]
        cpu_server, cpu_kernels = _cpu_s([server]) - cpu_before[0], _cpu_s(_kernels(server)) - cpu_before[1]
        running = _kernels(server)
        sizes = _rss_mb(running)
        figures = {
            "one_visitor_ready_s": round(alone, 2),
            "one_closed_kernel_gone_s": round(beacon_s, 1),
            "first_ready_s": round(min(times), 2),
            "median_ready_s": round(statistics.median(times), 2),
            "last_ready_s": round(max(times), 2),
            "last_over_one": round(max(times) / alone, 1),
            "pages_failed": n - len(shown),
            "page_errors": len(errors),
            "server_cpu_s": round(cpu_server, 1),  # Voila's process while the class opened the page
            "kernels_cpu_s": round(cpu_kernels, 1),  # the kernels then (those of the pool ran the page before)
            "kernels_open": len(running),
            "culled_while_open": culled(log.read_text()) - culled_before,
            "cpu_s_per_session": round((cpu_server + cpu_kernels) / n, 2),  # the server's: Voila and the kernels
            "browsers_cpu_s": round(cpu_browsers, 1),  # Chromium's, on this machine too (a student's own in a class)
            "session_kernel_rss_mb": round(statistics.median(sizes), 1),
            "all_kernels_rss_mb": round(sum(sizes), 1),
        }
        n_beacon = n // 2
        closed = time.monotonic()
        for i, (_, page) in enumerate(opened):
            await page.close(run_before_unload=i < n_beacon)  # with the beacon, as a browser closing a tab
        await asyncio.sleep(1)
        await browser.close()
    sessions = {p.pid for p in running}  # the kernels of the pages just closed (pre-started ones refill apart)
    beaconed = None
    while time.monotonic() - closed < 200:
        alive = sessions & {p.pid for p in _kernels(server)}
        if beaconed is None and len(alive) <= n - n_beacon:
            beaconed = time.monotonic() - closed
        if not alive:
            break
        await asyncio.sleep(1)
    gone_s = time.monotonic() - closed
    while time.monotonic() - closed < 200 and len(_kernels(server)) != pool_size:
        await asyncio.sleep(1)  # and the pool refilled
    return figures | {
        "closed_with_beacon_gone_s": round(beaconed, 1) if beaconed is not None else float("nan"),
        "all_session_kernels_gone_s": round(gone_s, 1),
        "kernels_after": len(_kernels(server)),
        "errors": errors[:3],
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sessions", type=int, default=8)
    parser.add_argument(
        "--arrive-after",
        type=float,
        default=80.0,
        help="seconds between the pool filling and the class opening the page (default 80: past the cull time)",
    )
    parser.add_argument("--out", type=Path, default=ROOT / "reports" / "app_class.json")
    args = parser.parse_args()
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("app_class: chromium is not installed (apt-get install chromium); skipped")
        return 0
    settings = ServeSettings.for_class(args.sessions)  # as python -m dak.app --class-size SESSIONS
    from servers import serve  # the browser tests' server: a free port, waited for, always stopped

    log = Path(tempfile.mkdtemp(prefix="dak-app-class-")) / "voila.log"
    env = voila_command(0, settings=settings)[1]
    figures: dict[str, float | int | str] = {
        "sessions": args.sessions,
        "pool_size": settings.pool_size,
        "max_kernels": settings.max_kernels,
        "arrive_after_s": args.arrive_after,
    }
    with serve(lambda port: voila_command(port, settings=settings)[0], log, "/", env=env, name="Voila") as url:
        port = url.rsplit(":", 1)[1]
        (proc,) = [p for p in psutil.process_iter(["cmdline"]) if f"--port={port}" in (p.info["cmdline"] or [])]
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and "is filled" not in log.read_text():
            time.sleep(0.5)  # the pool filled: each pre-started kernel ran page 1
        time.sleep(3)
        pool = _rss_mb(_kernels(proc))
        figures["pool_kernel_rss_mb"] = round(statistics.median(pool), 1) if pool else float("nan")
        ran = [_cpu_s([k]) for k in _kernels(proc)]  # each ran page 1 once, before any visitor: paid in advance
        figures["pool_kernel_cpu_s"] = round(statistics.median(ran), 1) if ran else float("nan")
        figures |= asyncio.run(_class(url, args.sessions, chromium, proc, settings.pool_size, args.arrive_after, log))
    from targets import APP_CLASS_TARGETS

    for key, value in figures.items():
        target = APP_CLASS_TARGETS.get(key)
        verdict = "" if target is None else f"  target {target:g}: {'meets' if value <= target else 'MISSES'}"
        print(f"app_class: {key:28} {value}{verdict}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
