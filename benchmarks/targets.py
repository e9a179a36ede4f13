"""The speed targets of the control-loop paths, in one place, beside the benchmarks that measure them.

``make bench`` (``test_speed.py``, ``c_speed.py``) measures against them, ``summary.py`` prints them
beside the medians, and the user guide quotes them (``tests/test_prose.py`` checks its pages against this file).
"""

#: median seconds per call, by benchmark (``benchmarks/test_speed.py``)
SPEED_TARGETS_S: dict[str, float] = {
    "test_shape_one_float": 3e-6,
    "test_shape_million_pressures": 0.3,
    "test_pressure_for_opening_one_float": 10e-6,
    "test_pressure_for_opening_100k": 0.1,
    "test_measure_one_photograph_1600x1200": 0.3,
    "test_detect_one_photograph_4000x3000": 0.5,
    # 120 frames of a 1280 x 720 sweep at 30 fps or faster: decoded, followed, mapped and checked, start-up included
    "test_measure_720p_video_120_frames": 120 / 30,
    "test_detect_720p_video_120_frames": 120 / 30,
    # issue 38: the drawn video of the development video's kind at 60 frames per second, the process's start-up included
    "test_dak_detect_tape_video_start_up_included": 180 / 60,
    # issue 39: a 1280 x 960 photograph's centreline (dak outline) in 0.2 s or less
    "test_centreline_one_photograph_1280x960": 0.2,
}

#: the frames of the drawn tape video (``test_dak_detect_tape_video_start_up_included``)
TAPE_VIDEO_FRAMES = 180

#: the frames of the video benchmarks (their targets are this many frames at 30 frames per second)
VIDEO_BENCH_FRAMES = 120

#: ``shape`` of 10^6 pressures may take at most this many times numpy's sin + cos of 7 x 10^6 angles
SHAPE_TO_SINCOS_RATIO_TARGET = 2.0

#: median seconds per call of the exported C header in double (``benchmarks/c_speed.py``)
C_SPEED_TARGETS_S: dict[str, float] = {
    "shape": 0.15e-6,
    "pressure_for_opening": 2e-6,
}

#: the C ``shape`` must be at least this many times faster than the Python scalar path of the same run
C_SPEEDUP_TARGET = 15.0

#: the app's first page (``benchmarks/app_class.py``): opened by one visitor while a pre-started kernel is free, the
#: last of a class of 8 opening it together, and the kernels after every page is closed
APP_CLASS_TARGETS: dict[str, float] = {
    "one_visitor_ready_s": 2.0,
    "last_over_one": 4.0,  # the last of a class within 4 times one visitor alone, both measured in one run
    "pages_failed": 0,
    "culled_while_open": 0,
    "all_session_kernels_gone_s": 120.0,
}
