"""Reading a video frame by frame with PyAV (``av``), whose wheels carry FFmpeg's libraries.

No system ffmpeg is needed. Frame k is at ``k / fps`` seconds from the video's start (the stream's
average frame rate); a sweep adds the log's offset to it. Frames are decoded one at a time, as RGB
``uint8`` arrays, so a long video never sits in memory.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from dak.core.exceptions import DataError

#: file names a command treats as a video rather than a photograph or a table
VIDEO_SUFFIXES = (".mp4", ".mov", ".m4v", ".avi", ".mkv", ".webm")


def is_video(path: str | Path) -> bool:
    """Whether a path names a video by its suffix (``.mp4``, ``.mov``, ``.m4v``, ``.avi``, ``.mkv``, ``.webm``)."""
    return Path(path).suffix.lower() in VIDEO_SUFFIXES


@dataclass(frozen=True)
class VideoInfo:
    """What a video's header says: its frame rate, frame count and size."""

    fps: float
    n_frames: int
    width_px: int
    height_px: int

    @property
    def duration_s(self) -> float:
        """The time of the last frame, ``(n_frames - 1) / fps``."""
        return (self.n_frames - 1) / self.fps


def _open(path: Path):
    import av

    if not path.is_file():
        raise DataError("cannot read file (No such file or directory)", path)
    try:
        container = av.open(str(path))
    except (av.FFmpegError, OSError, ValueError) as exc:
        raise DataError(f"cannot decode the video ({_reason(exc)})", path) from None
    if not container.streams.video:
        container.close()
        raise DataError("the file holds no video stream", path)
    return container


def _reason(exc: Exception) -> str:
    text = str(exc)
    return text.split("] ", 1)[-1].split(":", 1)[0] if "]" in text else text


def video_info(path: str | Path) -> VideoInfo:
    """The frame rate, number of frames and size of a video.

    The count is the stream's own; a container that does not record it is decoded once to count.

    Raises
    ------
    DataError
        Naming the file, if it cannot be opened or decoded, or holds no video stream.
    """
    path = Path(path)
    container = _open(path)
    try:
        stream = container.streams.video[0]
        rate = stream.average_rate or stream.guessed_rate
        if not rate:
            raise DataError("the video does not say its frame rate", path)
        fps = float(Fraction(rate))
        n = int(stream.frames or 0)
        width, height = int(stream.codec_context.width), int(stream.codec_context.height)
    finally:
        container.close()
    if n <= 0:
        n = sum(1 for _ in read_frames(path))
    if n == 0:
        raise DataError("the video has no frames", path)
    return VideoInfo(fps, n, width, height)


def read_frames(path: str | Path) -> Iterator[np.ndarray]:
    """Each frame of the video in turn, as ``(H, W, 3)`` RGB ``uint8``.

    Raises
    ------
    DataError
        Naming the file, if it cannot be decoded (at the start or at a frame).
    """
    import av

    path = Path(path)
    container = _open(path)
    try:
        stream = container.streams.video[0]
        stream.thread_type = "AUTO"
        k = 0
        try:
            for frame in container.decode(stream):
                yield frame.to_ndarray(format="rgb24")
                k += 1
        except (av.FFmpegError, OSError, ValueError) as exc:
            raise DataError(f"cannot decode the video at frame {k} ({_reason(exc)})", path) from None
        if k == 0:
            raise DataError("cannot decode the video (no frame could be read)", path)
    finally:
        container.close()


def write_video(path: str | Path, frames, fps: float = 30.0, crf: int = 18, pix_fmt: str = "yuv444p") -> Path:
    """Encode RGB frames (``uint8`` or float in 0..1) as H.264 in an MP4, deterministically (one thread).

    Used for the synthetic example sweep and the tests' short videos.
    """
    import av

    path = Path(path)
    with av.open(str(path), "w") as out:
        stream = None
        for image in frames:
            if image.dtype != np.uint8:
                image = np.clip(np.round(np.asarray(image) * 255), 0, 255).astype(np.uint8)
            if stream is None:
                stream = out.add_stream("libx264", rate=Fraction(fps).limit_denominator(1001))
                stream.width, stream.height = image.shape[1], image.shape[0]
                stream.pix_fmt = pix_fmt
                stream.options = {"crf": str(crf), "preset": "medium"}
                stream.codec_context.thread_count = 1
            for packet in stream.encode(av.VideoFrame.from_ndarray(np.ascontiguousarray(image), format="rgb24")):
                out.mux(packet)
        if stream is not None:
            for packet in stream.encode():
                out.mux(packet)
    return path
