"""The SYNTHETIC example sweep under ``data/examples/sweep``: a video of four inflation cycles and its pressure log.

The README example's 5-chamber actuator (``data/examples/geometry.json``) is filmed at 30 frames per
second, 6 px/mm, by a phone on a stand 8 deg out of square, with 3 mm red beads, a checkerboard and
lined paper behind. Its angles have a **known hysteresis**: on the way down each angle is
``c_j P (1 - P / P_max)`` degrees above its inflation curve (:data:`HYSTERESIS_DEG_PER_BAR`), so the
loop closes at 0 and at ``P_max``; and each cycle shifts every angle by its own small offset (the
cycle-to-cycle variation a real actuator shows), reached during the hold at 0 that opens the cycle. The pressure sensor logs at 100 Hz in kPa, with
noise, on a clock that starts :data:`LOG_LEAD_S` before the video (``--offset-s 0.5``).

:func:`make_sweep_example` writes the video, ``LOG.csv``, ``FRAME.json``, and the truth:
``truth.json`` (the two branches' coefficients and the cycles' offsets) and ``truth_angles.csv``
(every frame's pressure, branch and angles at its time). Each frame is the mean of three instants over half
the frame interval (motion blur), with its own exposure (1 % flicker) and sensor noise.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from dak.examples.photographs import BOARD, EXAMPLE_COEFFICIENTS, example_model
from dak.examples.scene import Scene, photograph, tilted_camera

FPS = 30.0
#: the video's size (height, width) and scale, and where it looks (mm)
SIZE_PX = (720, 736)
SCALE_PX_PER_MM = 6.0
CENTRE_MM = (14.0, -8.0)
TILT_DEG, TILT_AXIS_DEG, ROLL_DEG = 8.0, 35.0, -3.0
MARKER_DIAMETER_MM = 3.0
MARKER = {"diameter_mm": MARKER_DIAMETER_MM, "appearance": "220,40,40"}
#: the pressure cycle (s): a hold at 0, a raised-cosine inflation to P_MAX, a hold, a deflation
HOLD_S, RAMP_S = 0.4, 1.5
P_MAX_BAR = 1.0
N_CYCLES = 4
#: deflation minus inflation, per angle: c_j P (1 - P / P_max) deg, so c_j / 4 deg at P_max / 2
HYSTERESIS_DEG_PER_BAR = (4.0, 6.0, 8.0, 10.0, 12.0)
#: each cycle's offset of angle j is CYCLE_SD_DEG * j / N * z, z standard normal
CYCLE_SD_DEG = 0.5
#: the log starts this long before the video (the example's ``--offset-s``), and runs on this long after it
LOG_LEAD_S = 0.5
LOG_TAIL_S = 0.5
#: the sensor's sampling rate and noise
LOG_RATE_HZ = 100.0
LOG_NOISE_BAR = 0.001
#: the shutter is open for this share of the frame interval, drawn as this many instants averaged (motion blur)
EXPOSURE_SHARE = 0.5
EXPOSURE_INSTANTS = 7
#: the sensor's noise (SD, of 1) and the exposure's change from frame to frame (SD, relative)
NOISE = 0.006
FLICKER = 0.01


def cycle_s() -> float:
    """The length of one cycle (s)."""
    return 2 * (HOLD_S + RAMP_S)


def duration_s() -> float:
    """The video's length (s): the cycles and a last hold at 0."""
    return N_CYCLES * cycle_s() + HOLD_S


def true_pressure(t_s: np.ndarray, n_cycles: int = N_CYCLES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pressure (bar), its branch (``inflate``, ``deflate``, ``hold``) and cycle (1, 2, ...) at video times."""
    t = np.asarray(t_s, dtype=float)
    cycle = np.minimum(np.floor(t / cycle_s()).astype(int), n_cycles - 1)
    u = t - cycle * cycle_s()
    p = np.zeros_like(t)
    branch = np.full(t.shape, "hold", dtype=object)
    up = (u >= HOLD_S) & (u < HOLD_S + RAMP_S)
    top = (u >= HOLD_S + RAMP_S) & (u < 2 * HOLD_S + RAMP_S)
    down = (u >= 2 * HOLD_S + RAMP_S) & (u < cycle_s())
    p[up] = 0.5 * P_MAX_BAR * (1 - np.cos(math.pi * (u[up] - HOLD_S) / RAMP_S))
    p[top] = P_MAX_BAR
    p[down] = 0.5 * P_MAX_BAR * (1 + np.cos(math.pi * (u[down] - 2 * HOLD_S - RAMP_S) / RAMP_S))
    branch[up], branch[down] = "inflate", "deflate"
    return p, branch, cycle + 1


def branch_coefficients() -> dict[str, np.ndarray]:
    """The drawn coefficients of each branch (deg, bar): ``{"inflate": (N, 3), "deflate": (N, 3)}``."""
    inflate = np.array(EXAMPLE_COEFFICIENTS, dtype=float)
    c = np.array(HYSTERESIS_DEG_PER_BAR)
    deflate = inflate + np.column_stack([np.zeros_like(c), c, -c / P_MAX_BAR])
    return {"inflate": inflate, "deflate": deflate}


def drawn_hysteresis() -> tuple[np.ndarray, np.ndarray]:
    """Each angle's drawn hysteresis: its largest gap ``c_j P_max / 4`` (deg, at ``P_max / 2``) and its loop's area
    ``c_j P_max^2 / 6`` (deg bar), the gap ``c_j P (1 - P / P_max)`` at its largest and integrated over 0..P_max."""
    c = np.array(HYSTERESIS_DEG_PER_BAR)
    return c * P_MAX_BAR / 4, c * P_MAX_BAR**2 / 6


def cycle_offsets(seed: int = 11) -> np.ndarray:
    """``(N_CYCLES, N)``: each cycle's offset of every angle (deg)."""
    n = len(EXAMPLE_COEFFICIENTS)
    z = np.random.default_rng(seed).standard_normal((N_CYCLES, n))
    return CYCLE_SD_DEG * z * (np.arange(1, n + 1) / n)


def true_angles(
    pressure_bar: np.ndarray, branch: np.ndarray, cycle: np.ndarray, offsets: np.ndarray, t_s: np.ndarray | None = None
) -> np.ndarray:
    """``(frames, N)``: the angles drawn at each frame (a hold is on both branches: they meet at 0 and P_max).

    Each cycle's offset holds from its inflation on; with the times ``t_s``, the hold at 0 that opens a cycle
    moves from the last cycle's offset to its own, so that the finger never jumps.
    """
    coef = branch_coefficients()
    p = np.asarray(pressure_bar, dtype=float)
    powers = np.stack([np.ones_like(p), p, p**2], axis=-1)
    up, down = powers @ coef["inflate"].T, powers @ coef["deflate"].T
    phi = np.where((np.asarray(branch) == "deflate")[:, None], down, up)
    index = np.asarray(cycle) - 1
    shift = offsets[index]
    if t_s is not None:
        u = np.asarray(t_s, dtype=float) - index * cycle_s()
        share = np.clip(u / HOLD_S, 0.0, 1.0)[:, None]
        shift = offsets[np.maximum(index - 1, 0)] * (1 - share) + offsets[index] * share
    return phi + shift


def camera():
    """The phone on its stand."""
    return tilted_camera(
        CENTRE_MM, SCALE_PX_PER_MM, SIZE_PX, tilt_deg=TILT_DEG, tilt_axis_deg=TILT_AXIS_DEG, roll_deg=ROLL_DEG
    )


def sweep_frames(angles_deg: np.ndarray, seed: int = 2027):
    """The video's frames, as float32 RGB: one background, the sensor noise and the exposure new in each.

    Parameters
    ----------
    angles_deg
        ``(frames, sub-exposures, N)``: the angles at instants spread over each frame's exposure; the frame is
        their mean (motion blur, as a phone's shutter open for half the frame interval draws a moving bead).

    Yields
    ------
    numpy.ndarray
        Each frame in turn, ``(H, W, 3)`` float32 RGB in 0..1.
    """
    model = example_model()
    cam = camera()
    scene = Scene(background="lined", board=BOARD, marker_diameter_mm=MARKER_DIAMETER_MM)
    lengths, base = model.geometry.lengths_array(), np.array(model.geometry.base_mm)
    flicker = 1 + FLICKER * np.random.default_rng(seed).standard_normal(len(angles_deg))
    for k, instants in enumerate(angles_deg):
        pictures = []
        for phi in instants:
            r = np.radians(phi)
            chain = np.cumsum(np.column_stack([lengths * np.cos(r), lengths * np.sin(r)]), axis=0)
            joints = np.vstack([base, base + chain])
            pictures.append(photograph(joints, cam, scene, seed=seed, noise=0.0))
        image = np.mean(pictures, axis=0) * flicker[k]
        image += np.random.default_rng(seed + 1 + k).normal(0.0, NOISE, image.shape).astype(np.float32)
        yield np.clip(image, 0.0, 1.0).astype(np.float32)


def pressure_log(seed: int = 5):
    """The sensor's log: ``time_s`` on its own clock (the video starts at :data:`LOG_LEAD_S`) and ``pressure_kpa``."""
    import pandas as pd

    rng = np.random.default_rng(seed)
    t_log = np.arange(0, LOG_LEAD_S + duration_s() + LOG_TAIL_S, 1 / LOG_RATE_HZ)
    p, _, _ = true_pressure(np.clip(t_log - LOG_LEAD_S, 0, None))
    p = p + rng.normal(0, LOG_NOISE_BAR, len(p))
    return pd.DataFrame({"time_s": np.round(t_log, 3), "pressure_kpa": np.round(np.maximum(p, 0) * 100, 2)})


def make_sweep_example(folder, seed: int = 2027, seconds: float | None = None, name: str = "sweep.mp4") -> Path:
    """Write the example sweep into ``folder``: the video, ``LOG.csv``, ``FRAME.json``, ``truth.json`` and
    ``truth_angles.csv``. ``seconds`` cuts the video short (the tests' short sweeps)."""
    import pandas as pd

    from dak.vision.video import write_video

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    n_frames = int(round((seconds if seconds is not None else duration_s()) * FPS))
    t = np.arange(n_frames) / FPS
    p, branch, cycle = true_pressure(t)
    offsets = cycle_offsets()
    phi = true_angles(p, branch, cycle, offsets, t)
    # the instants of each exposure, centred on the frame's time
    spread = (np.arange(EXPOSURE_INSTANTS) - (EXPOSURE_INSTANTS - 1) / 2) / EXPOSURE_INSTANTS * EXPOSURE_SHARE / FPS
    instants = np.clip(t[:, None] + spread[None, :], 0, None).ravel()
    pi, bi, ci = true_pressure(instants)
    blurred = true_angles(pi, bi, ci, offsets, instants).reshape(n_frames, EXPOSURE_INSTANTS, -1)
    write_video(folder / name, sweep_frames(blurred, seed), FPS)
    pressure_log().to_csv(folder / "LOG.csv", index=False, lineterminator="\n")
    frame = {"reference": BOARD.frame_reference(), "marker": MARKER}
    (folder / "FRAME.json").write_text(json.dumps(frame, indent=2) + "\n")
    coef = branch_coefficients()
    truth = {
        "note": "SYNTHETIC: the branches and cycle offsets the example sweep was drawn from (deg, bar)",
        "inflate": coef["inflate"].tolist(),
        "deflate": coef["deflate"].tolist(),
        "cycle_offsets_deg": offsets.round(6).tolist(),
        "log_offset_s": LOG_LEAD_S,
        "fps": FPS,
    }
    (folder / "truth.json").write_text(json.dumps(truth, indent=2) + "\n")
    rows = {"frame": np.arange(n_frames), "time_s": np.round(t, 6), "pressure_bar": p, "branch": branch, "cycle": cycle}
    table = pd.DataFrame(rows)
    for j in range(phi.shape[1]):
        table[f"phi{j + 1}_deg"] = phi[:, j]
    table.round(6).to_csv(folder / "truth_angles.csv", index=False, lineterminator="\n")
    return folder / name


def sweep_angles(n_cycles: int = N_CYCLES, noise_deg: float = 0.05, seed: int = 3, offsets_seed: int = 11):
    """The example sweep's angles as ``dak measure`` would write them, without drawing a frame: the true angles of
    every frame plus independent measurement noise, each frame's branch its true one (for tests and teaching).

    Returns
    -------
    pandas.DataFrame
        ``frame, time_s, pressure_bar, branch, trial, chamber, phi_deg``.
    """
    import pandas as pd

    n_frames = int(round((n_cycles * cycle_s() + HOLD_S) * FPS))
    t = np.arange(n_frames) / FPS
    p, branch, cycle = true_pressure(t, n_cycles)
    z = np.random.default_rng(offsets_seed).standard_normal((n_cycles, len(EXAMPLE_COEFFICIENTS)))
    offsets = CYCLE_SD_DEG * z * (np.arange(1, z.shape[1] + 1) / z.shape[1])
    phi = true_angles(p, branch, cycle, offsets, t)
    phi = phi + np.random.default_rng(seed).normal(0, noise_deg, phi.shape)
    n = phi.shape[1]
    return pd.DataFrame(
        {
            "frame": np.repeat(np.arange(n_frames), n),
            "time_s": np.repeat(t, n),
            "pressure_bar": np.repeat(p, n),
            "branch": np.repeat(branch, n),
            "trial": np.repeat(cycle.astype(str), n),
            "chamber": np.tile(np.arange(1, n + 1), n_frames),
            "phi_deg": phi.ravel(),
        }
    )
