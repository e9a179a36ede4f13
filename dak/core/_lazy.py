"""Lazy attribute access for packages (scientific Python's SPEC 1, through ``lazy_loader``), so ``import dak`` stays
light and ``dak.stats.fitting`` still works after it.

The submodules a package gives are read from its folder (:func:`public_submodules`, ``pkgutil``), not listed by hand:
a list kept by hand went stale as modules were added, and ``dak.stats.fitting`` raised ``AttributeError`` after
``import dak`` unless something had imported it first.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
from collections.abc import Callable
from typing import Any


def public_submodules(package: str) -> tuple[str, ...]:
    """Every module and subpackage in ``package``'s folder whose name does not start with ``_``, sorted."""
    module = sys.modules.get(package) or importlib.import_module(package)
    return tuple(sorted(m.name for m in pkgutil.iter_modules(module.__path__) if not m.name.startswith("_")))


def attach(
    package: str, names: dict[str, str] | None = None, module_globals: dict | None = None
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``: each public submodule (:func:`public_submodules`), and each
    ``name: module`` of ``names`` (``package.<module>.<name>``), imported on first access by ``lazy_loader.attach``.

    ``__dir__`` lists those and the package's own public globals (``module_globals``, its ``globals()``), not the
    names its imports leave there (``annotations``, ``Any``).
    """
    import lazy_loader

    by_module: dict[str, list[str]] = {}
    for name, module in (names or {}).items():
        by_module.setdefault(module, []).append(name)
    submodules = public_submodules(package)
    getattr_, _, _ = lazy_loader.attach(package, submodules=set(submodules), submod_attrs=by_module)
    listed = set(submodules) | set(names or {})

    def __dir__() -> list[str]:
        own = set()
        if module_globals is not None:
            own = {
                k
                for k, v in module_globals.items()
                if not k.startswith("_") and k != "annotations" and getattr(v, "__module__", package).startswith("dak")
            }
            own |= set(module_globals.get("__all__", ()))
        return sorted(listed | own)

    return getattr_, __dir__
