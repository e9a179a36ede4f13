"""Measuring the markers in photographs (Section 4.2, Figure 9; method steps b and d).

One module per step, in the order a photograph goes through them: :mod:`~dak.vision.images` (reading),
:mod:`~dak.vision.detection` (the markers, not yet named: the look, :mod:`~dak.vision.colour`; the
candidates, :mod:`~dak.vision.candidates`; the outline, :mod:`~dak.vision.outline`), :mod:`~dak.vision.frame` (``FRAME.json`` and
``CAMERA.json``), :mod:`~dak.vision.plane` (lens, checkerboard, homography), :mod:`~dak.vision.identify`
(which disc is which), :mod:`~dak.vision.measure` (the whole photograph, the tables and the checks),
:mod:`~dak.vision.overlay` (pictures of a measurement), :mod:`~dak.vision.accuracy` (errors against the truth, the error budget),
:mod:`~dak.vision.clicked` (points clicked by hand), :mod:`~dak.vision.tags` (printed ArUco and AprilTag tags), :mod:`~dak.vision.centreline` (a finger without marks, by its outline); :mod:`dak.workflows.measuring` does what the commands do.
A video sweep goes through :mod:`~dak.vision.video` (its frames), :mod:`~dak.vision.tracking` (the
markers followed from frame to frame) and :mod:`~dak.vision.sweep` (every frame measured with one plane map).
The synthetic photographs and videos the tests and examples measure are drawn by :mod:`dak.examples`,
which this package never imports: nothing here draws what it measures.

``dak.vision.detect(image, appearance, diameter_px=None)`` and ``dak.vision.read_image(path)`` are the
two calls most users need.
"""

from __future__ import annotations

from dak.core._lazy import attach, public_submodules

#: the public submodules, read from the folder (a list kept by hand went stale)
MODULES = public_submodules(__name__)
FUNCTIONS = {"detect": "detection", "read_image": "images", "measure_image": "measure", "load_frame": "frame"}

__all__ = sorted(MODULES + tuple(FUNCTIONS))

__getattr__, __dir__ = attach(__name__, FUNCTIONS, globals())
