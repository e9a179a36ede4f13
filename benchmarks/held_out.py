"""The detector scored on scenes drawn at random: files held out by construction (``make held-out``).

Rules tuned to the photographs at hand pass those photographs and no others. Each kind below draws the failures
that real photographs showed (issue 38), with the scene's parameters drawn at random over the ranges those
photographs span: exposure, colours, sizes, tilt, JPEG quality, blur. Every draw is seeded, so a run prints the
same numbers on any machine (within the last pixel's rounding); no draw was looked at to choose a constant.

Before a change to the detector, run ``make held-out``; after it, check that no kind fell. The detector is given
what a user types: the colour ``220,40,40`` and a diameter 10 % off. A scene passes when every mark is found within
a fifth of its diameter and nothing else is.

Kinds:

``webcam``
    640 x 480 at JPEG quality 60-85: beads 16-26 px, over-exposed to a pale salmon (R at 255, G 160-200,
    B 130-170), on a pink strip between dark grey ribs, a checkerboard behind.
``webcam_pale``
    The same, over-exposed further: light up to 1.4 times, the beads nearly the strip's pink.
``tape``
    Red tape bands under a translucent skin on lined paper: one saturated band at the clamp, 1.2-1.6 times
    the others, five pale ones with a glitter texture, ``--shape any``.
``tape_video``
    The tape scene as eight frames of a video bending on, the tip band turning towards edge-on over the last five
    (to 60-80 deg: a sliver of a fifth to a half of its width), followed by one tracker; a scene is whole when
    every frame is (the score counts frames).
``sizes``
    Beads on wood, styrofoam, lined or plain paper, a hand in half the scenes, one of them 1.7-2.1 times the
    others, with the count known.
``edge``
    Vivid beads 40-60 px on a dark strip over a checkerboard, one partly hidden by the strip's edge, out of
    focus by 1-8 px.
``classic``
    The development photographs' kind: red beads on a purple strip, a hand, a date stamp, exposure 0.7-1.3.
"""

from __future__ import annotations

import argparse
import io
import sys
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from typing import NamedTuple

import numpy as np

RED = "220,40,40"


class Drawn(NamedTuple):
    """One scene drawn: the picture, each mark's true centre (px), a mark's diameter (px) and the call's arguments."""

    image: np.ndarray
    truth_px: np.ndarray
    diameter_px: float
    guess_px: float
    shape: str = "round"
    count: int | None = None
    frames: tuple[np.ndarray, ...] = ()  # a video's frames (``image`` its first), followed by one tracker
    truths_px: tuple[np.ndarray, ...] = ()  # each frame's marks


def _jpeg(image: np.ndarray, quality: float) -> np.ndarray:
    """The picture as a camera writes it: 8-bit JPEG at ``quality`` (chroma at half resolution), read back."""
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.round(np.clip(image, 0, 1) * 255).astype(np.uint8)).save(buffer, "JPEG", quality=int(quality))
    return np.asarray(Image.open(io.BytesIO(buffer.getvalue()))).astype(np.float32) / 255


def _model():
    from dak.examples.photographs import example_model

    return example_model()


def _ten_percent_off(rng: np.random.Generator, diameter_px: float) -> float:
    return float(diameter_px * rng.choice([0.9, 1.1]))


def _webcam(rng: np.random.Generator, seed: int, *, pale: bool) -> Drawn:
    from dak.examples.photographs import REFERENCE_MM
    from dak.examples.scene import Board, Scene, photograph, tilted_camera

    joints = np.vstack([REFERENCE_MM, _model().shape(rng.uniform(0.05, 0.75))])
    diameter = rng.uniform(16, 26)
    scale = rng.uniform(6.5, 8.0)  # the strip and its reference fill the webcam's view
    camera = tilted_camera(
        tuple(joints.mean(axis=0)), scale, (480, 640), tilt_deg=rng.uniform(0, 12),
        tilt_axis_deg=rng.uniform(0, 180), roll_deg=rng.uniform(-20, 20),
    )  # fmt: skip
    if pale:
        green = rng.uniform(0.6, 0.8)
        bead, light = (1.0, green, green - rng.uniform(0.05, 0.15)), None
    else:  # drawn so that the photograph shows them at R 255, G 160-200, B 130-170
        light = rng.uniform(1.1, 1.35)
        green = rng.uniform(0.63, 0.78)
        blue = rng.uniform(0.51, min(0.67, green - 0.03))
        bead = (1.0, green / light, blue / light)
    strip = (rng.uniform(0.8, 0.92), rng.uniform(0.45, 0.62), rng.uniform(0.55, 0.68))
    board = Board((11, 8), 6.0, (rng.uniform(-45, -35), rng.uniform(-35, -25)))
    ribs = (rng.uniform(3, 5), rng.uniform(1.0, 2.0), (0.3, 0.3, 0.32))
    light = rng.uniform(1.1, 1.4) if light is None else light
    scene = Scene(
        background="plain", board=board, reference_mm=REFERENCE_MM, marker_rgb=bead,
        marker_diameter_mm=diameter / scale, body_rgb=strip, ribs=ribs, light=light,
    )  # fmt: skip
    image = _jpeg(photograph(joints[1:], camera, scene, seed=seed), rng.uniform(60, 85))
    return Drawn(image, camera.to_pixels(joints), diameter, _ten_percent_off(rng, diameter))


def webcam(rng: np.random.Generator, seed: int) -> Drawn:
    """Over-exposed salmon beads on a pink ribbed strip, at webcam size and JPEG quality."""
    return _webcam(rng, seed, pale=False)


def webcam_pale(rng: np.random.Generator, seed: int) -> Drawn:
    """The webcam's beads over-exposed further, nearly the strip's pink."""
    return _webcam(rng, seed, pale=True)


def _tape_scene(rng: np.random.Generator):
    """The tape scene's camera, look and guess, drawn once (a video keeps them for all its frames)."""
    from dak.examples.scene import Scene, tilted_camera

    diameter = rng.uniform(15, 30)
    camera = tilted_camera(
        (22.0, 14.0), diameter / 3.0, (768, 720), tilt_deg=rng.uniform(0, 8), tilt_axis_deg=rng.uniform(0, 180)
    )
    vivid = np.array([rng.uniform(0.75, 0.9), rng.uniform(0.05, 0.12), rng.uniform(0.06, 0.14)])
    skin = np.array([rng.uniform(0.88, 0.95), rng.uniform(0.86, 0.93), rng.uniform(0.84, 0.93)])
    through = rng.uniform(0.35, 0.6)  # the same tape seen through more skin: mixed with the skin's colour
    pale = tuple(np.clip((1 - through) * vivid + through * skin + rng.normal(0, 0.02, 3), 0, 1))
    scene = Scene(
        background="lined", marker="band", marker_rgbs=(tuple(vivid),) + (pale,) * 5,
        marker_scales=(rng.uniform(1.2, 1.6),) + (0.8,) * 5, marker_texture="glitter",
        skin_over_marks=(0.92, 0.92, 0.90, rng.uniform(0.25, 0.45)), marker_diameter_mm=3.0,
        body_rgb=(0.88, 0.88, 0.86), body_thickness_mm=6.0,
    )  # fmt: skip
    return diameter, camera, scene


def tape(rng: np.random.Generator, seed: int) -> Drawn:
    """Pale glitter tape under a translucent skin beside a saturated band at the clamp, on lined paper."""
    from dak.examples.scene import photograph

    joints = _model().shape(rng.uniform(0.05, 0.75))
    diameter, camera, scene = _tape_scene(rng)
    image = _jpeg(photograph(joints, camera, scene, seed=seed), rng.uniform(70, 90))
    # the guess: an end band's equal-area diameter (about three quarters of its length), 10 % off
    return Drawn(image, camera.to_pixels(joints), diameter, _ten_percent_off(rng, 0.75 * diameter), "any")


def tape_video(rng: np.random.Generator, seed: int) -> Drawn:
    """The tape scene as eight frames of a video bending on, its tip band turning towards edge-on over the last
    five (from face-on in the fourth frame to 60-80 deg in the eighth, about its own length: it keeps its length
    across the strip and narrows along it): the marks followed by one tracker (``dak detect`` on a video), the look
    learned on the first frame."""
    import dataclasses

    from dak.examples.scene import photograph

    start = rng.uniform(0.05, 0.4)
    diameter, camera, scene = _tape_scene(rng)
    quality = rng.uniform(70, 90)
    guess = _ten_percent_off(rng, 0.75 * diameter)
    last_turn_deg = rng.uniform(60, 80)  # drawn after the rest, which stays as it was before the turn was drawn
    frames, truths = [], []
    for k, pressure in enumerate(np.linspace(start, start + 0.35, 8)):
        joints = _model().shape(pressure)
        turn = np.radians(last_turn_deg * max(k - 3, 0) / 4)
        shown = dataclasses.replace(scene, marker_turns=(1.0,) * 5 + (float(np.cos(turn)),))
        frames.append(_jpeg(photograph(joints, camera, shown, seed=seed, noise_seed=1000 * seed + k), quality))
        truths.append(camera.to_pixels(joints))
    return Drawn(frames[0], truths[0], diameter, guess, "any", frames=tuple(frames), truths_px=tuple(truths))


def _finger(
    rng: np.random.Generator,
    diameters_px: tuple[float, float],
    size_px: tuple[int, int],
    mm: float,
    tilt_deg: float,
    roll_deg: float = 0.0,
):
    """A finger at a random pressure, a mark's diameter (px) and a camera that sees it ``mm`` per diameter, tilted
    up to ``tilt_deg`` about a random axis and rolled up to ``roll_deg`` either way."""
    from dak.examples.scene import tilted_camera

    joints = _model().shape(rng.uniform(0.05, 0.75))
    diameter = rng.uniform(*diameters_px)
    tilt, axis = rng.uniform(0, tilt_deg), rng.uniform(0, 180)
    roll = rng.uniform(-roll_deg, roll_deg) if roll_deg else 0.0
    camera = tilted_camera(
        tuple(joints.mean(axis=0)), diameter / mm, size_px, tilt_deg=tilt, tilt_axis_deg=axis, roll_deg=roll
    )
    return joints, diameter, camera


def sizes(rng: np.random.Generator, seed: int) -> Drawn:
    """Beads of one colour, one of them about twice the others, with the count known."""
    from dak.examples.scene import Scene, photograph

    joints, diameter, camera = _finger(rng, (18, 40), (800, 1000), 2.5, 12)
    scales = [1.0] * len(joints)
    scales[int(rng.integers(0, len(joints)))] = rng.uniform(1.7, 2.1)
    scene = Scene(
        background=str(rng.choice(["wood", "plain", "styrofoam", "lined"])), hand=bool(rng.random() < 0.5),
        marker_scales=tuple(scales), marker_diameter_mm=2.5,
    )  # fmt: skip
    image = _jpeg(photograph(joints, camera, scene, seed=seed), rng.uniform(75, 92))
    return Drawn(image, camera.to_pixels(joints), diameter, _ten_percent_off(rng, diameter), count=len(joints))


def edge(rng: np.random.Generator, seed: int) -> Drawn:
    """Vivid beads on a dark strip over a checkerboard, one partly hidden by the strip's edge, out of focus."""
    from dak.examples.scene import Board, Scene, photograph

    joints, diameter, camera = _finger(rng, (40, 60), (1500, 2000), 2.5, 10)
    grey = rng.uniform(0.1, 0.35)
    scene = Scene(
        background="plain", board=Board((13, 9), 8.0, (rng.uniform(-36, -24), rng.uniform(-36, -24))),
        marker_diameter_mm=2.5, body_rgb=(grey, grey, grey + 0.01), body_thickness_mm=rng.uniform(2.5, 4.0),
        marker_rgb=(rng.uniform(0.75, 0.9), rng.uniform(0.03, 0.1), rng.uniform(0.05, 0.12)),
        hidden=(int(rng.integers(1, len(joints))),),
    )  # fmt: skip
    image = _jpeg(photograph(joints, camera, scene, seed=seed, blur_px=rng.uniform(1, 8)), rng.uniform(80, 92))
    return Drawn(image, camera.to_pixels(joints), diameter, _ten_percent_off(rng, diameter))


def classic(rng: np.random.Generator, seed: int) -> Drawn:
    """Red beads on a purple strip, a hand and a date stamp: the development photographs' kind."""
    from dak.examples.scene import Scene, photograph

    joints, diameter, camera = _finger(rng, (25, 60), (1200, 1600), 2.0, 15, roll_deg=30)
    scene = Scene(
        background=str(rng.choice(["wood", "plain", "styrofoam", "lined"])), hand=bool(rng.random() < 0.5),
        date_stamp="2018 03 12" if rng.random() < 0.5 else None, light=rng.uniform(0.7, 1.3),
    )  # fmt: skip
    image = _jpeg(photograph(joints, camera, scene, seed=seed, blur_px=rng.uniform(0.5, 3)), rng.uniform(75, 92))
    return Drawn(image, camera.to_pixels(joints), diameter, _ten_percent_off(rng, diameter))


KINDS: dict[str, Callable[[np.random.Generator, int], Drawn]] = {
    "webcam": webcam, "webcam_pale": webcam_pale, "tape": tape, "tape_video": tape_video,
    "sizes": sizes, "edge": edge, "classic": classic,
}  # fmt: skip


def draw(kind: str, k: int) -> Drawn:
    """Scene ``k`` of ``kind``: the same picture on every run (its parameters and its noise seeded by both)."""
    rng = np.random.default_rng([1000 + k, sum(map(ord, kind))])
    return KINDS[kind](rng, 100 + k)


class Score(NamedTuple):
    """A scene's score: marks found within a fifth of a diameter, marks drawn, detections left over, errors (d)."""

    found: int
    marks: int
    extra: int
    errors: tuple[float, ...]

    @property
    def whole(self) -> bool:
        """Every mark found and nothing else."""
        return self.found == self.marks and self.extra == 0


def _matched(got: list, truth_px: np.ndarray, diameter_px: float) -> Score:
    """Detections against the marks drawn: found within a fifth of a diameter (each once), left over, errors."""
    centres = np.array([[d.u_px, d.v_px] for d in got]).reshape(-1, 2)
    used: set[int] = set()
    errors = []
    for truth in truth_px:
        distance = np.hypot(*(centres - truth).T) if len(centres) else np.array([np.inf])
        k = int(np.argmin(distance))
        errors.append(round(float(distance[k] / diameter_px), 3))
        if distance[k] <= 0.2 * diameter_px and k not in used:
            used.add(k)
    return Score(len(used), len(truth_px), len(centres) - len(used), tuple(errors))


def score(drawn: Drawn) -> Score:
    """:func:`dak.vision.regions.detect_marks` on a drawn scene, as a user calls it, against the drawn marks; for a
    video, :class:`dak.vision.tracking.Tracker` over its frames, and the score the frames whole of all (``found``),
    the detections left over in all (``extra``) and each frame's largest error (``errors``)."""
    from dak.vision.regions import detect_marks
    from dak.vision.tracking import Tracker

    if not drawn.frames:
        got = detect_marks(drawn.image, RED, drawn.guess_px, drawn.shape, count=drawn.count)
        return _matched(got, drawn.truth_px, drawn.diameter_px)
    tracker = Tracker(RED, drawn.guess_px, shape=drawn.shape, count=drawn.count)
    each = [_matched(tracker.update(f), t, drawn.diameter_px) for f, t in zip(drawn.frames, drawn.truths_px)]
    whole = sum(e.whole for e in each)
    return Score(whole, len(each), sum(e.extra for e in each), tuple(max(e.errors) for e in each))


def _scored(job: tuple[str, int]) -> tuple[str, int, Score]:
    kind, k = job
    return kind, k, score(draw(kind, k))


def run(argv: list[str] | None, description: str, names: list[str], scored: Callable) -> tuple[list[str], list]:
    """A held-out run from its command line: ``(kinds, results)``, each result ``scored((kind, k))`` for scene ``k``
    of each kind asked for (of ``names``), in processes."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("scenes", nargs="?", type=int, default=30, help="scenes of each kind (default 30)")
    parser.add_argument("--kinds", default=",".join(names), help="comma-separated, of: " + ", ".join(names))
    parser.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    args = parser.parse_args(argv)
    kinds = [k for k in args.kinds.split(",") if k]
    unknown = sorted(set(kinds) - set(names))
    if unknown:
        parser.error(f"no kind {', '.join(unknown)}; the kinds are {', '.join(names)}")
    with ProcessPoolExecutor(args.jobs) as pool:
        return kinds, list(pool.map(scored, [(kind, k) for kind in kinds for k in range(args.scenes)]))


def main(argv: list[str] | None = None) -> int:
    kinds, results = run(argv, __doc__.splitlines()[0], list(KINDS), _scored)
    for kind in kinds:
        rows = [(k, s) for name, k, s in results if name == kind]
        whole = sum(s.whole for _, s in rows)
        found, marks, extra = (sum(getattr(s, f) for _, s in rows) for f in ("found", "marks", "extra"))
        print(f"{kind}: {whole}/{len(rows)} scenes whole; marks {found}/{marks}, extra {extra}")
        for k, s in rows:
            if not s.whole:
                print(f"  scene {k}: {s.found}/{s.marks}, extra {s.extra}; errors (diameters) {list(s.errors)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
