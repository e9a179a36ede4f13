"""``dak outline`` scored on fingers drawn at random: files held out by construction (``make held-out``).

The centreline's tests draw a few fingers and were passed on them; this draws many, with the parameters drawn at
random over the ranges labs photograph: the finger's look and width, the background, the camera's scale and tilt,
what is beside the finger (a tube, a tag on its tip, a glare, a clamp band), the pressure, the JPEG quality. Every
draw is seeded, so a run prints the same numbers on any machine (within the last pixel's rounding); no draw was
looked at to choose a constant.

The finger bends smoothly through the model's joints (a cubic spline, :data:`PER_LINK` points a link), as a real
finger does. A line passes when it meets what issue 39 asks of the drawn fingers: its tip tangent within 1 deg of
the drawn midline's at the tip, every joint between the ends within 0.5 mm of the midline, and its length within
3 mm short and 0.5 mm long of the midline's (the end face is left out). The worst of each is printed, so a line that
fails by a hair is told from one that fails by far.

Kinds:

``bright``
    A white finger on matte black, ribs of another colour, a tube beside its base and a tag on its tip in half the
    scenes each, square-on or up to 25 deg out of square; the direction it leaves its base in found by itself.
``translucent``
    A two-sided finger seen through its skin on lined paper, clamped at its middle by a dark band, a tape's glare
    over one half in half the scenes; each half measured, ``toward_deg`` telling them apart.
``coloured``
    A coloured finger on plain paper, styrofoam or wood, the colour typed as a user reads it off (10 % off in each
    channel); ribs in half the scenes.
"""

from __future__ import annotations

import io
import math
import sys
from typing import NamedTuple

import numpy as np

#: what a line must meet (issue 39, on drawn fingers)
TIP_DEG, JOINT_MM, SHORT_MM, LONG_MM = 1.0, 0.5, 3.0, 0.5


class Line(NamedTuple):
    """One line's errors against its drawn midline (``error`` names what went wrong when it was not found)."""

    tip_deg: float
    joint_mm: float
    length_mm: float  # the line's length less the midline's
    error: str = ""

    @property
    def passed(self) -> bool:
        return (
            not self.error
            and abs(self.tip_deg) <= TIP_DEG
            and self.joint_mm <= JOINT_MM
            and -SHORT_MM <= self.length_mm <= LONG_MM
        )


#: points drawn per link: the finger bends smoothly through the model's joints, as a real one does, not as straight
#: links with a kink at each joint (which would leave the last link, one and a half widths long, little straight
#: line for a tip's tangent)
PER_LINK = 10


def _smooth(joints_mm: np.ndarray) -> np.ndarray:
    """``PER_LINK`` points per link on a cubic spline through the joints, by arc length (the joints among them)."""
    from scipy.interpolate import CubicSpline

    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(joints_mm, axis=0).T))]
    return CubicSpline(s, joints_mm, bc_type="natural")(np.linspace(0.0, s[-1], PER_LINK * (len(s) - 1) + 1))


def _jpeg(image: np.ndarray, quality: float) -> np.ndarray:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.round(np.clip(image, 0, 1) * 255).astype(np.uint8)).save(buffer, "JPEG", quality=int(quality))
    return np.asarray(Image.open(io.BytesIO(buffer.getvalue())))


def _measured(image, appearance, camera, midline_mm, toward_deg=None) -> Line:
    from dak.core.exceptions import UsageError
    from dak.vision.accuracy import centreline_errors
    from dak.vision.centreline import centreline

    base = tuple(camera.to_pixels(midline_mm[:1])[0])
    try:
        line = centreline(image, appearance, base, toward_deg)
    except UsageError as exc:
        return Line(math.nan, math.nan, math.nan, str(exc)[:80])
    length, truth, joints, tip = centreline_errors(line, camera, midline_mm)
    return Line(tip, float(joints[PER_LINK:-PER_LINK:PER_LINK].max()), length - truth)  # at the model's joints


def _toward(camera, midline_mm) -> float:
    step = np.diff(camera.to_pixels(midline_mm[:2]), axis=0)[0]
    return math.degrees(math.atan2(-step[1], step[0]))


def bright(rng: np.random.Generator, seed: int) -> list[Line]:
    from dak.examples.photographs import example_model
    from dak.examples.scene import Scene, body_midline, photograph, tilted_camera

    joints = _smooth(example_model().shape(rng.uniform(0.1, 0.8)))
    thickness = rng.uniform(6.0, 10.0)
    grey = rng.uniform(0.82, 0.95)
    scene = Scene(
        background="black", marker="none", body_rgb=(grey, grey, grey - rng.uniform(0, 0.04)),
        body_thickness_mm=thickness,
        ribs=(rng.uniform(3, 5), rng.uniform(0.5, 1.0), (0.85, 0.80, 0.45)) if rng.random() < 0.5 else None,
        tube=(rng.uniform(2.0, 3.0), (0.85, 0.85, 0.85)) if rng.random() < 0.5 else None,
        tip_tag=(0, 6.0) if rng.random() < 0.5 else None,
    )  # fmt: skip
    tilt = rng.uniform(0, 25) if rng.random() < 0.5 else 0.0
    camera = tilted_camera(
        tuple(joints.mean(axis=0)), rng.uniform(7, 10), (960, 1280), tilt_deg=tilt,
        tilt_axis_deg=rng.uniform(0, 180), roll_deg=rng.uniform(-30, 30),
    )  # fmt: skip
    image = _jpeg(photograph(joints, camera, scene, seed=seed), rng.uniform(70, 92))
    return [_measured(image, "bright", camera, body_midline(joints, thickness))]


def translucent(rng: np.random.Generator, seed: int) -> list[Line]:
    from dak.examples.photographs import example_model
    from dak.examples.scene import Scene, body_midline, photograph, tilted_camera

    half = example_model().shape(rng.uniform(0.1, 0.7))
    rel = half - half[0]
    upper = half[0] + np.column_stack([rel[:, 1], rel[:, 0]])
    lower = half[0] + np.column_stack([rel[:, 1], -rel[:, 0]])
    joints = _smooth(np.vstack([lower[::-1], upper[1:]]))
    middle = PER_LINK * (len(half) - 1)
    thickness = rng.uniform(5.0, 7.0)
    glare = None
    if rng.random() < 0.5:
        glare = (rng.uniform(15, 35), rng.uniform(8, 14), rng.uniform(0.3, 0.5))
        if rng.random() < 0.5:
            glare += (rng.uniform(0.08, 0.15),)  # within the body: a hole in its look
    scene = Scene(
        background="lined", marker="none",
        body_rgb=(rng.uniform(0.5, 0.6), rng.uniform(0.58, 0.66), rng.uniform(0.7, 0.8)),
        body_opacity=rng.uniform(0.7, 0.9), body_thickness_mm=thickness, clamp_at=middle, glare=glare,
    )  # fmt: skip
    camera = tilted_camera(
        tuple(joints.mean(axis=0)), rng.uniform(5.5, 7.0), (736, 720), tilt_deg=rng.uniform(0, 10),
        tilt_axis_deg=rng.uniform(0, 180),
    )  # fmt: skip
    image = _jpeg(photograph(joints, camera, scene, seed=seed), rng.uniform(70, 92))
    midline = body_midline(joints, thickness)
    return [
        _measured(image, "dark", camera, half_mm, _toward(camera, half_mm))
        for half_mm in (midline[middle:], midline[middle::-1])
    ]


def coloured(rng: np.random.Generator, seed: int) -> list[Line]:
    from dak.examples.photographs import example_model
    from dak.examples.scene import Scene, body_midline, photograph, tilted_camera

    joints = _smooth(example_model().shape(rng.uniform(0.1, 0.8)))
    thickness = rng.uniform(6.0, 10.0)
    body = tuple(rng.uniform([0.35, 0.2, 0.45], [0.55, 0.35, 0.7]))  # a purple finger
    scene = Scene(
        background=str(rng.choice(["plain", "styrofoam", "wood"])), marker="none", body_rgb=body,
        body_thickness_mm=thickness,
        ribs=(rng.uniform(3, 5), rng.uniform(0.5, 1.0), (0.3, 0.2, 0.35)) if rng.random() < 0.5 else None,
    )  # fmt: skip
    camera = tilted_camera(
        tuple(joints.mean(axis=0)), rng.uniform(6, 9), (720, 960), tilt_deg=rng.uniform(0, 15),
        tilt_axis_deg=rng.uniform(0, 180), roll_deg=rng.uniform(-30, 30),
    )  # fmt: skip
    image = _jpeg(photograph(joints, camera, scene, seed=seed), rng.uniform(70, 92))
    typed = ",".join(str(int(round(255 * c * rng.uniform(0.9, 1.1)))) for c in body)
    return [_measured(image, typed, camera, body_midline(joints, thickness))]


KINDS = {"bright": bright, "translucent": translucent, "coloured": coloured}


def _scored(job: tuple[str, int]) -> tuple[str, int, list[Line]]:
    kind, k = job
    seed = 1000 * (list(KINDS).index(kind) + 1) + k
    return kind, k, KINDS[kind](np.random.default_rng(seed), seed)


def main(argv: list[str] | None = None) -> int:
    from held_out import run  # beside this file, as make held-out runs it

    kinds, results = run(argv, __doc__.splitlines()[0], list(KINDS), _scored)
    for kind in kinds:
        lines = [(k, i, line) for name, k, got in results if name == kind for i, line in enumerate(got)]
        found = [line for _, _, line in lines if not line.error]
        worst = (
            f"; worst tip {max(abs(x.tip_deg) for x in found):.2f} deg, joint {max(x.joint_mm for x in found):.2f} mm"
            if found
            else ""
        )
        print(f"outline {kind}: {sum(x.passed for _, _, x in lines)}/{len(lines)} lines pass{worst}")
        for k, i, line in lines:
            if not line.passed:
                what = line.error or (
                    f"tip {line.tip_deg:+.2f} deg, joint {line.joint_mm:.2f} mm, length {line.length_mm:+.2f} mm"
                )
                print(f"  scene {k}" + (f" half {i}" if kind == "translucent" else "") + f": {what}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
