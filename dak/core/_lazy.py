"""Lazy attribute access for packages, so ``import dak`` stays light and ``dak.stats.uncertainty`` still works."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable
from typing import Any


def lazy_submodules(package: str, names: Iterable[str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` that imports ``package.<name>`` on first access, for each of ``names``."""
    allowed = frozenset(names)

    def __getattr__(name: str) -> Any:
        if name in allowed:
            return importlib.import_module(f"{package}.{name}")
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__


def lazy_names(package: str, names: dict[str, str], modules: Iterable[str] = ()) -> Callable[[str], Any]:
    """A module ``__getattr__`` that gives ``package.<module>.<name>`` for each ``name: module`` of ``names``,
    and ``package.<module>`` for each of ``modules``, each imported on first access."""
    submodule = lazy_submodules(package, modules)

    def __getattr__(name: str) -> Any:
        if name in names:
            return getattr(importlib.import_module(f"{package}.{names[name]}"), name)
        return submodule(name)

    return __getattr__
