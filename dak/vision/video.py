"""Reading a video frame by frame with PyAV (``av``), whose wheels carry FFmpeg's libraries.

No system ffmpeg is needed. Frame k is at its own presentation time from the first frame's, which is
``k / fps`` for a video of constant frame rate and what a phone's variable-rate video really recorded;
a sweep adds the log's offset to it. Frames are decoded one at a time, as RGB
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
    """A video's frame rate, frame count and size, and each frame's time (s) from the first frame's."""

    fps: float
    n_frames: int
    width_px: int
    height_px: int
    times_s: np.ndarray | None = None

    @property
    def duration_s(self) -> float:
        """The time of the last frame."""
        return float(self.times_s[-1]) if self.times_s is not None else (self.n_frames - 1) / self.fps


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
    """The frame rate, number of frames, size and frame times of a video.

    The times are the frames' presentation timestamps, read from the container without decoding (in
    presentation order, from the first frame's); a stream without timestamps gets ``k / fps``.

    Raises
    ------
    DataError
        Naming the file, if it cannot be opened or decoded, or holds no video stream.
    """
    import av

    path = Path(path)
    container = _open(path)
    try:
        stream = container.streams.video[0]
        rate = stream.average_rate or stream.guessed_rate
        if not rate:
            raise DataError("the video does not say its frame rate", path)
        fps = float(Fraction(rate))
        width, height = int(stream.codec_context.width), int(stream.codec_context.height)
        try:
            pts = sorted(packet.pts for packet in container.demux(stream) if packet.pts is not None)
        except (av.FFmpegError, OSError, ValueError) as exc:
            raise DataError(f"cannot decode the video ({_reason(exc)})", path) from None
        base = Fraction(stream.time_base) if stream.time_base else None
    finally:
        container.close()
    if pts and base is not None:
        times = np.array([float((t - pts[0]) * base) for t in pts])
    else:
        times = np.arange(sum(1 for _ in read_frames(path))) / fps
    if len(times) == 0:
        raise DataError("the video has no frames", path)
    return VideoInfo(fps, len(times), width, height, times)


def read_frames(path: str | Path, *, ahead: int = 0) -> Iterator[np.ndarray]:
    """Each frame of the video in turn, as ``(H, W, 3)`` RGB ``uint8``.

    ``ahead``: decode up to this many frames ahead in a thread of their own, so that decoding (FFmpeg, and the
    conversion to RGB) runs while the caller measures the frame before; the frames and their order are the same.

    Yields
    ------
    numpy.ndarray
        Each frame, ``(H, W, 3)`` RGB ``uint8``.

    Raises
    ------
    DataError
        Naming the file, if it cannot be decoded (at the start or at a frame).
    """
    frames = _decoded(Path(path))
    if ahead <= 0:
        yield from frames
        return
    yield from _in_a_thread(frames, ahead)


def _decoded(path: Path) -> Iterator[np.ndarray]:
    import av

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


_END = object()


def _in_a_thread(items: Iterator, ahead: int) -> Iterator:
    """The items of ``items``, produced by a thread of their own at most ``ahead`` in advance; an exception raised
    there is raised here, in its turn. Closing the iterator early stops the thread."""
    import queue
    import threading

    q: queue.Queue = queue.Queue(maxsize=ahead)
    stop = threading.Event()

    def put(item) -> bool:
        while not stop.is_set():
            try:
                q.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def produce() -> None:
        try:
            for item in items:
                if not put((item, None)):
                    return
            put((_END, None))
        except BaseException as exc:  # handed to the consumer, raised there
            put((_END, exc))
        finally:
            if hasattr(items, "close"):
                items.close()

    thread = threading.Thread(target=produce, name="dak-decode", daemon=True)
    thread.start()
    try:
        while True:
            item, exc = q.get()
            if item is _END:
                if exc is not None:
                    raise exc
                return
            yield item
    finally:
        stop.set()
        thread.join()


def write_video(
    path: str | Path, frames, fps: float = 30.0, crf: int = 18, pix_fmt: str = "yuv444p", times_s=None
) -> Path:
    """Encode RGB frames (``uint8`` or float in 0..1) as H.264 in an MP4, deterministically (one thread).

    Used for the synthetic example sweep and the tests' short videos. ``times_s`` (increasing, from 0) gives
    each frame its own time, as a phone's variable-rate video does; by default frame k is at ``k / fps``.
    """
    import av

    path = Path(path)
    with av.open(str(path), "w") as out:
        stream = None
        for k, image in enumerate(frames):
            if image.dtype != np.uint8:
                image = np.clip(np.round(np.asarray(image) * 255), 0, 255).astype(np.uint8)
            if stream is None:
                stream = out.add_stream("libx264", rate=Fraction(fps).limit_denominator(1001))
                stream.width, stream.height = image.shape[1], image.shape[0]
                stream.pix_fmt = pix_fmt
                stream.options = {"crf": str(crf), "preset": "medium"}
                stream.codec_context.thread_count = 1
                if times_s is not None:
                    stream.codec_context.time_base = Fraction(1, 1000)
            frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(image), format="rgb24")
            if times_s is not None:  # milliseconds, as phones write them
                frame.pts, frame.time_base = int(round(times_s[k] * 1000)), Fraction(1, 1000)
            for packet in stream.encode(frame):
                out.mux(packet)
        if stream is not None:
            for packet in stream.encode():
                out.mux(packet)
    return path
