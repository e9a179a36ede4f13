"""The speed targets of the control-loop paths, in one place.

``make bench`` (``benchmarks/``) measures against them, its summary prints them, notebook 07
and the README quote them (a test checks the README against this module).
"""

#: median seconds per call, by benchmark (``benchmarks/test_speed.py``)
SPEED_TARGETS_S: dict[str, float] = {
    "test_shape_one_float": 3e-6,
    "test_shape_million_pressures": 0.3,
    "test_pressure_for_opening_one_float": 10e-6,
    "test_pressure_for_opening_100k": 0.1,
}

#: ``shape`` of 10^6 pressures may take at most this many times numpy's sin + cos of 7 x 10^6 angles
SHAPE_TO_SINCOS_RATIO_TARGET = 2.0
