"""The app's errors reach the student as pages of its own (issue 42): a 404 of each kind, a 400, a 403, a 500, a
page whose kernel is lost, and a page the server is too busy to connect.

The fast tests render the pages as each part of the server does; the browser tests (``slow``) make each error
happen on a real server (:mod:`dak.app.application`, served by :func:`dak.app.voila_command`) and read what the
student sees: the app's error page (``.dak-error-page``, its words, a link home), never tornado's bare
``404: Not Found``, jupyter_server's page (whose rendering failed) or an empty body, and no traceback in the
server's log. The full page (503) is made to happen by ``tests/test_app.py``'s class test.
"""

from __future__ import annotations

import re
import time
import urllib.error
import urllib.request
import uuid

import jinja2
import pytest
from servers import serve

from dak.app import voila_command
from dak.app.application import error_page, with_app_errors


def _jupyter_server_templates() -> jinja2.Environment:
    """jupyter_server's templates, as Voila gives them to jupyter_server's handlers (``voila.app``)."""
    from jupyter_server.serverapp import DEFAULT_TEMPLATE_PATH_LIST

    environment = jinja2.Environment(
        loader=jinja2.FileSystemLoader(DEFAULT_TEMPLATE_PATH_LIST), extensions=["jinja2.ext.i18n"], autoescape=True
    )
    environment.install_null_translations()
    return environment


def _is_the_apps_page(text: str, status: int) -> bool:
    return 'class="dak-error-page"' in text and f'data-status="{status}"' in text and "the app's home page" in text


def test_jupyter_server_handlers_render_the_apps_error_page_which_needs_no_static_path():
    ns = {"status_code": 404, "status_message": "Not Found", "message": "Kernel does not exist: 5c8c", "exception": ""}
    plain = _jupyter_server_templates()
    with pytest.raises(jinja2.UndefinedError):  # what the student got before: the page itself failed
        plain.get_template("404.html").render(**ns)
    for name, status in (("404.html", 404), ("error.html", 500)):
        text = with_app_errors(_jupyter_server_templates()).get_template(name).render(**ns | {"status_code": status})
        assert _is_the_apps_page(text, status) and "static" not in text


@pytest.mark.parametrize(
    ("status", "advice"),
    [(404, "no page of the app at this address"), (500, "the server's log"), (503, "reload this page in a minute")],
)
def test_each_error_page_says_what_happened_and_what_to_do(status, advice):
    text = error_page(status, "Reason <b>", message="the <i>detail</i>", base_url="/app/")
    assert _is_the_apps_page(text, status) and advice in text and 'href="/app/"' in text
    assert "Reason &lt;b&gt;" in text and "the &lt;i&gt;detail&lt;/i&gt;" in text  # escaped
    assert not re.search(r"(src|href)=\"https?:", text)  # nothing from beyond the server


# --- on a real server, in Chromium --------------------------------------------------------------------------


def _get(url: str, method: str = "GET") -> tuple[int, str]:
    try:
        with urllib.request.urlopen(urllib.request.Request(url, method=method), timeout=60) as response:
            return response.status, response.read().decode()
    except urllib.error.HTTPError as error:
        return error.code, error.read().decode()


@pytest.fixture(scope="module")
def app_server(tmp_path_factory):
    """The app served with no pool (each page starts its own kernel, so that its kernel is known to be its own)."""
    from dak.app.server import ServeSettings

    log = tmp_path_factory.mktemp("voila-errors") / "voila.log"
    settings = ServeSettings(pool_size=0)
    env = voila_command(0, settings=settings)[1]
    with serve(lambda port: voila_command(port, settings=settings)[0], log, "/", env=env, name="Voila") as url:
        yield url, log


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_every_address_that_fails_answers_with_the_apps_page(app_server):
    url, log = app_server
    lost = f"/api/kernels/{uuid.uuid4()}/channels"  # a kernel culled or gone: its page's websocket asks for it
    for path, status in (
        ("/no-such-page", 404),  # nothing answers it (tornado's bare page before)
        ("/voila/render/no-such-page.ipynb", 404),
        ("/voila/files/no-such-picture.png", 404),
        ("/voila/static/no-such-script.js", 403),
        (lost, 404),  # jupyter_server's handler (its page failed to render before: no page at all)
        ("/voila/render/%ff.ipynb", 400),  # a URL that is not UTF-8 (Voila's page failed to render: an empty body)
    ):
        code, text = _get(url + path)
        assert code == status and _is_the_apps_page(text, status), (path, code, text[:300])
    assert "Traceback" not in log.read_text() and "Uncaught exception" not in log.read_text()
    code, text = _get(url + lost.rsplit("/", 1)[0])  # the API still answers a program in JSON
    assert code == 404 and text.startswith("{")


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_a_server_that_cannot_start_a_kernel_answers_with_the_apps_500_page(tmp_path):
    from dak.app.server import ServeSettings

    settings = ServeSettings(pool_size=0)
    env = voila_command(0, settings=settings)[1]
    no_kernels = "--KernelSpecManager.allowed_kernelspecs=['none']"  # a server whose Python kernel cannot start
    command = lambda port: [*voila_command(port, settings=settings)[0], no_kernels]  # noqa: E731
    with serve(command, tmp_path / "voila.log", "/", env=env, name="Voila") as url:
        code, text = _get(f"{url}/voila/render/your-finger.ipynb")
    assert code == 500 and _is_the_apps_page(text, 500) and "The server failed while it made this page" in text


def _open_with_its_kernel(browser, url: str, name: str, ready: str):
    page = browser.new_page()
    channels: list[str] = []
    page.on("websocket", lambda ws: channels.append(ws.url) if "/channels" in ws.url else None)
    page.goto(f"{url}/voila/render/{name}", wait_until="load")
    page.wait_for_selector(ready, timeout=120_000)
    (kernel_id,) = {re.search(r"/api/kernels/([0-9a-f-]+)/channels", c).group(1) for c in channels}
    return page, kernel_id


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_a_page_whose_kernel_is_shut_down_or_dies_says_so(browser, app_server):
    """A kernel shut down (as the culler does, here by the API) leaves its page's channel open and silent; a kernel
    that dies is restarted empty. Either way the page's widgets no longer answer, and the page says so."""
    import psutil

    url, _ = app_server
    page, kernel_id = _open_with_its_kernel(browser, url, "your-finger.ipynb", ".dak-upload-angles")
    assert page.locator(".dak-notice").count() == 0
    assert _get(f"{url}/api/kernels/{kernel_id}", method="DELETE")[0] == 204
    page.wait_for_selector(".dak-notice-lost", timeout=30_000)
    assert "lost its connection to the server" in page.locator(".dak-notice").inner_text()
    page.close()

    page, kernel_id = _open_with_its_kernel(browser, url, "your-finger.ipynb", ".dak-upload-angles")
    (process,) = [
        p for p in psutil.process_iter(["cmdline"]) if f"kernel-{kernel_id}.json" in " ".join(p.info["cmdline"] or [])
    ]
    process.kill()  # the kernel dies: jupyter_server restarts it, with none of the page's state
    page.wait_for_selector(".dak-notice-lost", timeout=30_000)
    page.close()


@pytest.mark.slow
@pytest.mark.xdist_group("app")
def test_a_page_not_connected_in_two_minutes_says_the_server_is_busy_and_clears_once_connected(browser, app_server):
    url, _ = app_server
    page = browser.new_page()
    page.clock.install()  # the page's timers, moved on below without waiting two minutes
    page.goto(f"{url}/voila/render/paper-finger.ipynb", wait_until="commit")
    page.wait_for_function("() => window.WebSocket.name === 'Watched'")  # the page's watch has started
    started = time.monotonic()
    page.clock.fast_forward("02:01")  # before its kernel (started for it, running the page) has connected
    page.wait_for_selector(".dak-notice-busy", timeout=10_000)
    assert time.monotonic() - started < 10
    assert "The server is busy: reload this page in a minute." in page.locator(".dak-notice").inner_text()
    page.wait_for_selector(".dak-finger-paper .dak-pressure", timeout=120_000)  # it connects after all
    page.wait_for_selector(".dak-notice", state="detached", timeout=30_000)
    page.close()
