"""Live video for the estimator: a camera device, a stream, or a recorded file played at its
own frame rate, read by a thread that keeps only the newest frame.

A live source never builds a backlog: when the estimator is still busy with a frame as the
next one arrives, the one waiting is replaced (dropped, counted). Each frame carries its
capture time: when the reader got it from the device, the stream or, for a file played
live, when its turn came at the file's frame rate.
"""
from __future__ import annotations

import math
import re
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

STREAM_SCHEMES = ("rtsp", "rtsps", "rtmp", "http", "https", "udp", "tcp", "srt")
OPEN_TIMEOUT_MS = 5000  # a stream that says nothing for this long is not there


class SourceError(ValueError):
    """A live source that cannot be opened: one line for the user."""


@dataclass
class CapturedFrame:
    """One frame: its index in the source (gaps are the frames dropped), the capture time
    (time.monotonic(), s; and Unix time, us, for time_usec) and the BGR image (None: the
    frame could not be decoded)."""
    index: int
    name: str
    capture_s: float
    capture_unix_us: int
    bgr: np.ndarray | None


def source_kind(source: str) -> str:
    """'device' (an index like 0 or /dev/video0), 'stream' (a URL) or 'path'."""
    if re.fullmatch(r"\d+", source) or source.startswith("/dev/"):
        return "device"
    m = re.match(r"([a-z][a-z0-9+.-]*)://", source)
    if m:
        if m.group(1) not in STREAM_SCHEMES:
            raise SourceError(f"{source}: not a stream this estimator reads (use "
                              f"{', '.join(s + '://' for s in STREAM_SCHEMES)})")
        return "stream"
    return "path"


def open_capture(source: str) -> tuple[cv2.VideoCapture, float]:
    """An opened cv2.VideoCapture for a device or a stream, and its frame rate (0 if it
    does not say); SourceError if nothing comes."""
    if re.fullmatch(r"\d+", source):
        capture = cv2.VideoCapture(int(source))
    elif source.startswith("/dev/"):
        if not Path(source).exists():
            raise SourceError(f"no camera device {source}")
        capture = cv2.VideoCapture(source)
    else:
        capture = cv2.VideoCapture(source, cv2.CAP_FFMPEG,
                                   [cv2.CAP_PROP_OPEN_TIMEOUT_MSEC, OPEN_TIMEOUT_MS,
                                    cv2.CAP_PROP_READ_TIMEOUT_MSEC, OPEN_TIMEOUT_MS])
    if not capture.isOpened():
        capture.release()
        raise SourceError(f"cannot open {source} (no such camera, or a stream that does "
                          "not answer)")
    capture.set(cv2.CAP_PROP_BUFFERSIZE, 1)  # a device's driver queue: the newest frame
    rate = capture.get(cv2.CAP_PROP_FPS)
    return capture, float(rate) if rate and math.isfinite(rate) and rate > 0 else 0.0


def capture_frames(capture: cv2.VideoCapture, first: np.ndarray | None = None
                   ) -> Iterator[tuple[str, np.ndarray | None]]:
    """A capture's frames (after first, one already read) until it ends or fails; the
    capture released at the end."""
    try:
        if first is not None:
            yield "", first
        while True:
            ok, frame = capture.read()
            if not ok or frame is None:
                return
            yield "", frame
    finally:
        capture.release()


class LiveSource:
    """Frames as they come, the newest first: a reader thread pulls ``frames`` (paced at
    pace_fps, for a file played live; None for a device or a stream, which pace
    themselves) and hands the estimator the latest one. ``dropped`` counts the frames
    replaced before the estimator took them."""

    def __init__(self, frames: Iterator[tuple[str, np.ndarray | None]],
                 pace_fps: float | None = None):
        self.dropped = 0
        self.captured = 0
        self._frames, self._pace = frames, pace_fps
        self._cv = threading.Condition()
        self._slot: CapturedFrame | None = None
        self._done = False
        self._error: BaseException | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._read, name="live-source", daemon=True)

    def start(self) -> None:
        """Starts reading (once the estimator is ready: frames before are not dropped)."""
        if not self._thread.is_alive() and not self._done:
            self._thread.start()

    def _read(self) -> None:
        start = time.monotonic()
        try:
            for k, (name, bgr) in enumerate(self._frames):
                if self._pace:
                    due = start + k / self._pace
                    if self._stop.wait(max(0.0, due - time.monotonic())):
                        break
                elif self._stop.is_set():
                    break
                frame = CapturedFrame(k, name, time.monotonic(), time.time_ns() // 1000, bgr)
                with self._cv:
                    self.dropped += self._slot is not None
                    self._slot = frame
                    self.captured += 1
                    self._cv.notify()
        except BaseException as e:  # handed to the estimating thread
            self._error = e
        finally:
            with self._cv:
                self._done = True
                self._cv.notify()

    def __iter__(self) -> Iterator[CapturedFrame]:
        self.start()
        while True:
            with self._cv:
                while self._slot is None and not self._done and not self._stop.is_set():
                    self._cv.wait(0.1)  # a timeout keeps a stop prompt
                if self._stop.is_set():
                    return
                frame, self._slot = self._slot, None
            if frame is None:
                if self._error is not None:
                    raise self._error
                return
            yield frame

    def stop(self) -> None:
        """Ends the iteration at the next frame (safe from a signal handler)."""
        self._stop.set()

    def close(self) -> None:
        """Stops the reader (the frames it holds are dropped and counted)."""
        self._stop.set()
        with self._cv:
            self.dropped += self._slot is not None
            self._slot = None
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
