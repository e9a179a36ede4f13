"""Voila as the app runs it (``python -m dak.app.application``): every error page is the app's own.

Voila serves three kinds of request, and each wrote its errors its own way:

- its pages (``/voila/render/...``, the home page) render ``error.html`` from the app's template;
- jupyter_server's handlers Voila mounts (a kernel's websocket, ``/api/kernels/...``) render ``404.html`` or
  ``error.html`` from jupyter_server's own templates, which call ``static_url``: Voila sets no static path,
  so rendering the page raised, and the student got no page at all (a kernel culled before its page connected
  ended there);
- an address nothing answers got tornado's bare ``404: Not Found``.

:class:`AppVoila` gives the second a template search path that starts at the app's template
(``dak.app.server.TEMPLATES_ROOT``), so that they find the app's ``error.html``; the third a handler
that renders the same page (:class:`NotFound`), as Voila's plain tornado handlers (its static files, a page's
files) now do too, and any handler whose own error page fails to render (:class:`AppErrors`). :mod:`dak.app.server` starts this module in place of
``python -m voila``; every option of Voila's command line is the same. This module is imported only by that
process, never by a page.
"""

from __future__ import annotations

import functools
from http import HTTPStatus
from pathlib import Path
from typing import Any

import jinja2
import tornado.web
from jupyter_server.utils import url_path_join
from voila.app import Voila

from dak.app.server import TEMPLATE, TEMPLATES_ROOT

#: the folder of the app's template, where ``error.html`` and the style it includes are
TEMPLATE_DIR = Path(TEMPLATES_ROOT) / "voila" / "templates" / TEMPLATE


@functools.cache
def _templates() -> jinja2.Environment:
    """The app's template folder, loaded once for the error pages the plain handlers write."""
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)), autoescape=True)


def error_page(status_code: int, status_message: str, message: str = "", base_url: str = "/") -> str:
    """The app's error page for ``status_code``, as every part of the server renders it (``error.html``)."""
    return (
        _templates()
        .get_template("error.html")
        .render(status_code=status_code, status_message=status_message, message=message, base_url=base_url)
    )


class AppErrors:
    """A mixin for a handler: its errors as the app's page, never tornado's bare one or an empty body.

    A jupyter_server handler writes its own error (an API's JSON, a page through the templates, which now
    find the app's ``error.html``); only if that raises (Voila's page handler did, on a URL that is not UTF-8)
    is the app's page written in its place. A plain tornado handler writes the app's page.
    """

    def write_error(self: Any, status_code: int, **kwargs: Any) -> None:
        from jupyter_server.base.handlers import JupyterHandler

        if isinstance(self, JupyterHandler):
            try:
                super().write_error(status_code, **kwargs)  # type: ignore[misc]
                return
            except Exception:
                self.log.warning("the %d page failed to render: the app's page written instead", status_code)
        exception = (kwargs.get("exc_info") or (None, None))[1]
        reason = getattr(exception, "reason", None) or HTTPStatus(status_code).phrase
        self.set_header("Content-Type", "text/html; charset=UTF-8")
        base_url = url_path_join(self.settings.get("base_url", "/"), "/")
        self.finish(error_page(status_code, reason, base_url=base_url))


class NotFound(AppErrors, tornado.web.RequestHandler):
    """An address nothing on the server answers: the app's 404 page."""

    def prepare(self) -> None:
        raise tornado.web.HTTPError(404)


def with_app_errors(environment: jinja2.Environment) -> jinja2.Environment:
    """``environment`` (jupyter_server's templates, as Voila gives its handlers) searching the app's template
    first, so that ``404.html`` and ``error.html`` render the app's page, which needs no ``static_url``."""
    paths = [str(TEMPLATE_DIR), *(p for p in environment.loader.searchpath if p != str(TEMPLATE_DIR))]
    environment.loader = jinja2.FileSystemLoader(paths)
    return environment


class AppVoila(Voila):
    """Voila whose every error page is the app's ``error.html`` (see the module's docstring)."""

    def init_settings(self) -> dict:
        settings = super().init_settings()
        server_env = settings["jinja2_env"]
        if server_env is not settings["voila_jinja2_env"]:  # jupyter_server 2: its handlers have their own templates
            with_app_errors(server_env)
        settings["default_handler_class"] = NotFound
        return settings

    def init_handlers(self) -> list:
        """Voila's handlers, each with the app's errors (:class:`AppErrors`)."""
        handlers = []
        for pattern, handler, *rest in super().init_handlers():
            if not issubclass(handler, AppErrors):
                handler = type(handler.__name__, (AppErrors, handler), {"__module__": __name__})
            handlers.append((pattern, handler, *rest))
        return handlers


main = AppVoila.launch_instance

if __name__ == "__main__":
    main()
