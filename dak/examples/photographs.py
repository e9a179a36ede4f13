"""The SYNTHETIC example photographs under ``data/examples/photos`` and ``data/examples/lens``, and how they are drawn.

Both show the README's made-up 5-chamber actuator (``data/examples/geometry.json``) at the shape of the
coefficients its angles were drawn from, photographed by :mod:`dak.examples.scene`: red beads 2 mm
across with a highlight and a darker rim, some partly hidden by the strip's edge; a 9 x 6 checkerboard
of 6 mm squares and four black reference dots in the bending plane; R on the clamp; wood, lined paper,
styrofoam and card behind; a hand, a date stamp, uneven light; a camera 6-20 deg out of square.

- ``photos/``: four photographs, no lens distortion, one ``FRAME`` file per reference kind, and the
  points a user might click in Fiji (``clicked_Results.csv``).
- ``lens/``: ten views of the board alone and three photographs of the finger through a lens with
  radial distortion ``k1 = -0.1``; ``CAMERA.json`` is what ``dak calibrate-camera`` writes for the views.

:func:`make_photo_examples` and :func:`make_lens_examples` write them again, byte for byte
(``tests/vision/test_examples.py`` checks).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dak.examples.scene import Board, Scene, board_view, photograph, save_jpeg, tilted_camera
from dak.io.outputs import write_csv

#: the coefficients the README's example angles were drawn from (deg, bar)
EXAMPLE_COEFFICIENTS = [[0, 30, -10], [0, 52, -16], [0, 75, -24], [0, 96, -30], [0, 115, -36]]
BOARD = Board((9, 6), 6.0, (6.0, -54.0))
DOTS_MM = ((-45.0, 24.0), (82.0, 24.0), (82.0, -58.0), (-45.0, -58.0))
REFERENCE_MM = (-20.0, -6.0)
SIZE_PX = (1200, 1600)
VIEW_CENTRE_MM = (19.0, -17.0)
MARKER = {"diameter_mm": 2.0, "appearance": "220,40,40"}
#: per photograph: pressure (kPa), background, tilt (deg), tilt axis (deg), roll (deg), hand, date stamp, hidden beads
PHOTOS = (
    (16, "wood", 20.0, 30.0, 4.0, True, "2026 03 02", (2,)),
    (32, "lined", 12.0, 120.0, -6.0, False, None, (1, 4)),
    (56, "styrofoam", 16.0, 250.0, 3.0, True, "2026 03 02", ()),
    (80, "plain", 6.0, 0.0, -10.0, False, "2026 03 02", (3,)),
)


def hidden_beads() -> set[tuple[float, int]]:
    """``(pressure_bar, joint)`` of the beads that the strip's edge partly hides in ``photos/`` (:data:`PHOTOS`)."""
    from dak.io.inputs import pressures_to_bar

    return {(float(pressures_to_bar([str(kpa)], "kPa")[0]), j) for kpa, *_, beads in PHOTOS for j in beads if j > 0}


#: per lens photograph: pressure (kPa), tilt, tilt axis, roll
LENS_PHOTOS = ((24, 10.0, 60.0, 0.0), (48, 8.0, 200.0, 5.0), (72, 12.0, 300.0, -4.0))
#: per board view: tilt, tilt axis, roll, board centre offset (mm), scale (px/mm)
BOARD_VIEWS = tuple(
    (tilt, axis, roll, offset, scale)
    for tilt, axis, roll, offset, scale in (
        (0.0, 0.0, 0.0, (0, 0), 16.0),
        (25.0, 0.0, 5.0, (-14, 6), 14.0),
        (25.0, 90.0, -8.0, (12, -7), 14.0),
        (30.0, 45.0, 12.0, (-3, 10), 13.0),
        (30.0, 135.0, -15.0, (10, 2), 13.0),
        (20.0, 200.0, 20.0, (-16, -9), 14.0),
        (32.0, 270.0, -3.0, (6, 12), 12.5),
        (15.0, 315.0, 30.0, (4, -3), 15.0),
        (28.0, 160.0, -25.0, (-8, -12), 13.5),
        (22.0, 20.0, 40.0, (-12, 10), 13.0),
    )
)
K1 = -0.1


def example_model():
    """The README example's actuator at its drawn coefficients (bar), as a :class:`dak.DAKModel`."""
    from dak.core.model import DAKModel
    from dak.io.config import DATA_DIR
    from dak.io.inputs import load_geometry

    geometry = load_geometry(DATA_DIR / "examples" / "geometry.json")
    return DAKModel(np.array(EXAMPLE_COEFFICIENTS, dtype=float), geometry, (0.0, 0.8))


def _frames() -> dict[str, dict]:
    return {
        "FRAME_markers.json": {"reference": {"kind": "markers", "reference_mm": list(REFERENCE_MM)}, "marker": MARKER},
        "FRAME_checkerboard.json": {"reference": BOARD.frame_reference(), "marker": MARKER},
        "FRAME_points.json": {
            "reference": {
                "kind": "points",
                "points_mm": [list(p) for p in DOTS_MM],
                "appearance": "dark",
                "diameter_mm": 4.0,
            },
            "marker": MARKER,
        },
    }


def _write_json(path: Path, data: dict) -> None:
    path.write_text(json.dumps(data, indent=2) + "\n")


def make_photo_examples(folder, seed: int = 2026, only: tuple[str, ...] | None = None) -> None:
    """Write ``photos/``: the photographs, ``IMAGES.csv``, ``truth.csv``, three ``FRAME`` files and clicked points.

    ``only`` names the photographs to draw (all by default); the tables are always written whole.
    """
    import pandas as pd

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    model = example_model()
    rng = np.random.default_rng(seed)
    images, truth, clicks = [], [], []
    for k, (kpa, background, tilt, axis, roll, hand, stamp, hidden) in enumerate(PHOTOS):
        joints = model.shape(kpa / 100.0)
        camera = tilted_camera(VIEW_CENTRE_MM, 10.0, SIZE_PX, tilt_deg=tilt, tilt_axis_deg=axis, roll_deg=roll)
        scene = Scene(
            background=background,
            board=BOARD,
            dots_mm=DOTS_MM,
            dot_diameter_mm=4.0,
            reference_mm=REFERENCE_MM,
            hand=hand,
            date_stamp=stamp,
            hidden=hidden,
        )
        name = f"synthetic_{kpa}kPa.jpg"
        if only is None or name in only:
            save_jpeg(photograph(joints, camera, scene, seed=seed + k), folder / name, quality=88)
        images.append({"image": name, "pressure_kpa": kpa})
        truth += [
            {"pressure_bar": kpa / 100.0, "joint": j, "x_mm": x, "y_mm": y}
            for j, (x, y) in enumerate(joints[1:], start=1)
        ]
        # what a careful user clicks in Fiji: every marker, R too, within about a third of a pixel, in any order
        px = camera.to_pixels(np.vstack([REFERENCE_MM, joints]))
        px = px + rng.normal(0.0, 0.3, px.shape)
        for u, v in px[rng.permutation(len(px))]:
            clicks.append({"Label": name, "X": round(u + 0.5, 2), "Y": round(v + 0.5, 2)})
    write_csv(pd.DataFrame(images), folder / "IMAGES.csv")
    write_csv(pd.DataFrame(truth), folder / "truth.csv")  # at 1e-9 mm (dak.io.precision)
    fiji = pd.DataFrame(clicks)
    fiji.insert(0, " ", np.arange(1, len(fiji) + 1))
    fiji.to_csv(folder / "clicked_Results.csv", index=False, lineterminator="\n")
    for name, frame in _frames().items():
        _write_json(folder / name, frame)


def lens_camera(tilt: float, axis: float, roll: float, centre=VIEW_CENTRE_MM, scale: float = 10.0):
    """The example lens: the photographs' camera with radial distortion k1 = -0.1."""
    return tilted_camera(centre, scale, SIZE_PX, tilt_deg=tilt, tilt_axis_deg=axis, roll_deg=roll, k1=K1)


def make_lens_examples(folder, seed: int = 77, only: tuple[str, ...] | None = None) -> None:
    """Write ``lens/``: ten board views, three photographs through the distorting lens, ``IMAGES.csv``,
    ``truth.csv`` and ``FRAME.json`` (``CAMERA.json`` is ``dak calibrate-camera``'s, on the views).

    ``only`` names the pictures to draw (all by default); the tables are always written whole.
    """
    import pandas as pd

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    board_centre = np.array(BOARD.corner_mm) + BOARD.square_mm * (np.array(BOARD.inner_corners) - 1) / 2
    for k, (tilt, axis, roll, offset, scale) in enumerate(BOARD_VIEWS, start=1):
        camera = lens_camera(tilt, axis, roll, tuple(board_centre + offset), scale)
        if only is None or f"board_{k:02d}.jpg" in only:
            save_jpeg(board_view(camera, BOARD, seed=seed + k), folder / f"board_{k:02d}.jpg", quality=85)
    model = example_model()
    images, truth = [], []
    for k, (kpa, tilt, axis, roll) in enumerate(LENS_PHOTOS):
        joints = model.shape(kpa / 100.0)
        scene = Scene(background="lined", board=BOARD, reference_mm=REFERENCE_MM)
        name = f"synthetic_lens_{kpa}kPa.jpg"
        save_jpeg(
            photograph(joints, lens_camera(tilt, axis, roll), scene, seed=seed + 50 + k), folder / name, quality=88
        )
        images.append({"image": name, "pressure_kpa": kpa})
        truth += [
            {"pressure_bar": kpa / 100.0, "joint": j, "x_mm": x, "y_mm": y}
            for j, (x, y) in enumerate(joints[1:], start=1)
        ]
    write_csv(pd.DataFrame(images), folder / "IMAGES.csv")
    write_csv(pd.DataFrame(truth), folder / "truth.csv")  # at 1e-9 mm (dak.io.precision)
    _write_json(folder / "FRAME.json", {"reference": BOARD.frame_reference(), "marker": MARKER})


#: ``outline/``: a finger without marks, bright on black, an air tube beside its base and a tag on a cap at its tip
OUTLINE_KPA = tuple(range(0, 81, 10))
OUTLINE_SIZE_PX = (480, 640)
#: ``outline/``'s checkerboard below the finger: its scale and its axes (``dak measure --markers outline``)
OUTLINE_BOARD = Board((4, 3), 3.0, (-16.0, 6.0))


def outline_camera():
    """The camera of ``outline/``: square to the plane, 7 px/mm, 640 x 480."""
    return tilted_camera((26.0, 4.0), 7.0, OUTLINE_SIZE_PX)


def outline_base_px() -> tuple[float, float]:
    """Where the finger of ``outline/`` leaves its clamp, in its pixels: the drawn midline's first point."""
    from dak.examples.scene import body_midline

    u, v = outline_camera().to_pixels(body_midline(example_model().shape(0.0), 8.0)[:1])[0]
    return float(u), float(v)


def make_outline_examples(folder, seed: int = 39) -> None:
    """Write ``outline/``: SYNTHETIC photographs of the example finger without marks at :data:`OUTLINE_KPA`, a
    checkerboard below it, with ``IMAGES.csv`` and ``FRAME.json``, for ``dak outline`` and ``dak measure --markers
    outline``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    model, camera = example_model(), outline_camera()
    scene = Scene(
        background="black", marker="none", body_rgb=(0.92, 0.92, 0.90), body_thickness_mm=8.0,
        ribs=(4.0, 0.8, (0.85, 0.80, 0.45)), tube=(2.5, (0.85, 0.85, 0.85)), tip_tag=(0, 6.0), board=OUTLINE_BOARD,
    )  # fmt: skip
    import pandas as pd

    images = []
    for k, kpa in enumerate(OUTLINE_KPA):
        image = photograph(model.shape(kpa / 100.0), camera, scene, seed=seed + k)
        save_jpeg(image, folder / f"finger_{kpa}kPa.jpg", quality=90)
        images.append({"image": f"finger_{kpa}kPa.jpg", "pressure_kpa": kpa})
    write_csv(pd.DataFrame(images), folder / "IMAGES.csv")
    _write_json(folder / "FRAME.json", {"reference": OUTLINE_BOARD.frame_reference()})  # no marks: no "marker"
