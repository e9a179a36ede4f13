"""Print each benchmark median beside its target, from pytest-benchmark's JSON (``make bench``)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from targets import (
    C_SPEED_TARGETS_S,
    C_SPEEDUP_TARGET,
    SHAPE_TO_SINCOS_RATIO_TARGET,
    SPEED_TARGETS_S,
    VIDEO_BENCH_FRAMES,
)


def _fmt(seconds: float) -> str:
    if seconds < 1e-6:
        return f"{seconds * 1e9:9.1f} ns"
    return f"{seconds * 1e6:9.2f} us" if seconds < 1e-3 else f"{seconds * 1e3:9.1f} ms"


def main(path: str) -> int:
    data = json.loads(Path(path).read_text())
    medians = {b["name"]: b["stats"]["median"] for b in data["benchmarks"]}
    machine = data["machine_info"]
    cpu = machine.get("cpu", {})
    print(
        f"\nmedians measured in one run on {data.get('datetime', '?')[:10]}: {cpu.get('brand_raw', 'cpu')}, "
        f"{cpu.get('count', '?')} cores, Python {machine.get('python_version', '?')}"
    )
    print(f"{'benchmark':42s} {'median':>12s} {'target':>12s}  verdict")
    for name, median in medians.items():
        target = SPEED_TARGETS_S.get(name)
        verdict = "" if target is None else ("meets" if median <= target else "MISSES")
        print(f"{name:42s} {_fmt(median)} {_fmt(target) if target else '':>12s}  {verdict}")
    sincos = medians.get("test_sin_cos_seven_million_angles")
    big = medians.get("test_shape_million_pressures")
    if sincos and big:
        ratio = big / sincos
        print(
            f"{'shape(1e6) / (sin + cos of 7e6)':42s} {ratio:9.2f} x  {f'{SHAPE_TO_SINCOS_RATIO_TARGET:.2f} x':>11s}  {'meets' if ratio <= SHAPE_TO_SINCOS_RATIO_TARGET else 'MISSES'}"
        )
    for name in ("test_measure_720p_video_120_frames", "test_detect_720p_video_120_frames"):
        if name in medians:
            fps = VIDEO_BENCH_FRAMES / medians[name]
            print(
                f"{name.replace('_120_frames', '') + ' (fps)':42s} {fps:9.1f}    {'30.0':>8s}    {'meets' if fps >= 30 else 'MISSES'}"
            )
    plain = medians.get("test_shape_one_float_plain_numpy")
    one = medians.get("test_shape_one_float")
    if plain and one:
        print(f"{'plain numpy / scalar path, one float':42s} {plain / one:9.2f} x")
    c_json = Path(path).with_name("benchmarks_c.json")
    if c_json.exists():
        _c_summary(json.loads(c_json.read_text()), one)
    return 0


def _c_summary(c: dict, python_scalar_s: float | None) -> None:
    """The exported C header's medians (``benchmarks/c_speed.py``) beside their targets and the Python scalar path."""
    print(f"\nthe exported C header ({c['compiler']}, -O2), same run:")
    for precision in ("double", "float"):
        for name in ("shape", "pressure_for_opening"):
            median = c[precision][f"{name}_ns"] * 1e-9
            target = C_SPEED_TARGETS_S[name] if precision == "double" else None
            verdict = "" if target is None else ("meets" if median <= target else "MISSES")
            label = f"C {name} ({precision})"
            print(f"{label:42s} {_fmt(median)} {_fmt(target) if target else '':>12s}  {verdict}")
        print(f"{'C sin + cos loop, ' + precision:42s} {_fmt(c[precision]['sincos_loop_ns'] * 1e-9)}")
    if python_scalar_s:
        speedup = python_scalar_s / (c["double"]["shape_ns"] * 1e-9)
        verdict = "meets" if speedup >= C_SPEEDUP_TARGET else "MISSES"
        print(
            f"{'Python scalar shape / C shape (double)':42s} {speedup:9.1f} x  {f'>= {C_SPEEDUP_TARGET:g} x':>11s}  {verdict}"
        )


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "reports/benchmarks.json"))
