"""The public API's docstrings, checked by numpydoc's own validator (``numpydoc.validate``) for what makes them
wrong rather than short: a public object without one, a parameter documented that the signature has not (a rename
left behind), prose parsed as a parameter, a generator without its Yields."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from typing import Protocol

import dak

#: numpydoc's checks that find a docstring wrong: no docstring (GL08), unknown parameters (PR02), a parameter
#: without description or with a malformed line (PR07, PR10: prose after the Parameters section), no Yields (YD01)
CHECKS = ("GL08", "PR02", "PR07", "PR10", "YD01")


def _public_objects() -> list[str]:
    """Every public function, class and method of dak, by its dotted name (the app's widgets and Protocols aside:
    a Protocol's methods are documented where they are implemented)."""
    names = []
    for info in pkgutil.walk_packages(dak.__path__, "dak."):
        if any(part.startswith("_") for part in info.name.split(".")[1:]) or info.name.startswith("dak.app"):
            continue
        module = importlib.import_module(info.name)
        for attr, obj in vars(module).items():
            if attr.startswith("_") or getattr(obj, "__module__", None) != info.name:
                continue
            if inspect.isfunction(obj):
                names.append(f"{info.name}.{attr}")
            elif inspect.isclass(obj) and Protocol not in obj.__mro__[1:]:
                names.append(f"{info.name}.{attr}")
                names += [
                    f"{info.name}.{attr}.{m}"
                    for m, f in vars(obj).items()
                    if not m.startswith("_") and (inspect.isfunction(f) or isinstance(f, property))
                ]
    return names


def test_no_public_docstring_is_wrong():
    from numpydoc.validate import validate

    wrong = [
        f"{name}: {code} {message}"
        for name in _public_objects()
        for code, message in validate(name)["errors"]
        if code in CHECKS
    ]
    assert wrong == [], "\n".join(wrong)


def renamed(pressure_bar: float) -> float:
    """A function whose parameter was renamed and whose docstring was not.

    Parameters
    ----------
    p
        The pressure.
    """
    return pressure_bar


def test_the_check_finds_a_rename_left_behind():
    from numpydoc.validate import validate

    codes = [code for code, _ in validate(f"{__name__}.renamed")["errors"] if code in CHECKS]
    assert "PR02" in codes
