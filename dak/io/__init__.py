"""Inputs and outputs: the project's paths (:mod:`~dak.io.config`), validated data (:mod:`~dak.io.inputs`)
and report files written atomically (:mod:`~dak.io.outputs`).

Importing this package loads nothing heavy; :mod:`dak.io.inputs` needs pandas.
"""

from dak.core._lazy import attach

__getattr__, __dir__ = attach(__name__, module_globals=globals())
