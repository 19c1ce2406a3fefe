"""Live video for the estimator: a camera device, a stream, or a recorded file played at its
own frame rate, read by a thread that keeps only the newest frame.

A live source never builds a backlog: when the estimator is still busy with a frame as the
next one arrives, the one waiting is replaced (dropped, counted). Each frame carries its
capture time: when the reader got it from the device or the stream or, for a file played
live, when its turn comes at the file's frame rate (a camera's, however late it is decoded).

A stream or a camera that stops giving frames is opened again (every RECONNECT_PERIOD_S, for
up to RECONNECT_FOR_S) before its end is taken as the run's; a video file's frame that does
not decode is a frame with the problem "unreadable", and the file read on past it.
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
RECONNECT_PERIOD_S = 1.0
RECONNECT_FOR_S = 10.0  # a stream gone this long has ended
# A video file's reads that fail in a row before it is taken to have ended (FFmpeg skips a
# corrupt packet on the next read).
MAX_FAILED_READS = 30


class SourceError(ValueError):
    """A live source that cannot be opened: one line for the user."""


@dataclass
class CapturedFrame:
    """One frame: its index in the source (gaps are the frames dropped), the capture time
    (time.monotonic(), s; and Unix time, us, for time_usec) and the image as decoded (BGR,
    or whatever the source gave; None: it could not be decoded, problem says why:
    "unreadable", "corrupt")."""
    index: int
    name: str
    capture_s: float
    capture_unix_us: int
    bgr: np.ndarray | None
    problem: str = ""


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


def capture_frames(capture: cv2.VideoCapture, first: np.ndarray | None = None,
                   reopen=None) -> Iterator[tuple[str, np.ndarray | None, str]]:
    """A capture's frames (name, image, problem) after first (one already read), until it
    ends; the capture released at the end. A file's read that fails is a frame that did
    not decode ("unreadable") when a later one does (MAX_FAILED_READS at most in a row); a
    live source's capture (reopen: a function that opens it again, or None) is reopened for
    up to RECONNECT_FOR_S before its end is taken."""
    try:
        if first is not None:
            yield "", first, ""
        failed = 0
        while True:
            ok, frame = capture.read()
            if ok and frame is not None:
                yield from (("", None, "unreadable") for _ in range(failed))
                failed = 0
                yield "", frame, ""
                continue
            if reopen is not None and _more_to_read(capture):  # broken, not at its end
                capture.release()
                capture = _reconnect(reopen)
                if capture is None:
                    return
                continue
            failed += 1
            if reopen is not None or failed >= MAX_FAILED_READS \
                    or not _more_to_read(capture):
                return
    finally:
        if capture is not None:
            capture.release()


def _more_to_read(capture: cv2.VideoCapture) -> bool:
    """Whether a capture has frames past the read position (one that does not say its
    length, a camera or a live stream: assumed so)."""
    count = capture.get(cv2.CAP_PROP_FRAME_COUNT)
    position = capture.get(cv2.CAP_PROP_POS_FRAMES)
    if not (count and math.isfinite(count) and count > 0):
        return True
    return position < count - 1


def _reconnect(reopen) -> cv2.VideoCapture | None:
    """The source opened again, trying every RECONNECT_PERIOD_S for RECONNECT_FOR_S; None
    if it does not come back."""
    deadline = time.monotonic() + RECONNECT_FOR_S
    while time.monotonic() < deadline:
        try:
            capture, _ = reopen()
            return capture
        except SourceError:
            time.sleep(RECONNECT_PERIOD_S)
    return None


class LiveSource:
    """Frames as they come, the newest first: a reader thread pulls ``frames`` (paced at
    pace_fps, for a file played live; None for a device or a stream, which pace
    themselves) and hands the estimator the latest one. ``dropped`` counts the frames
    replaced before the estimator took them."""

    def __init__(self, frames: Iterator[tuple[str, np.ndarray | None, str]],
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
        start, start_unix_us = time.monotonic(), time.time_ns() // 1000
        try:
            for k, (name, bgr, problem) in enumerate(self._frames):
                if self._pace:
                    # A file played live is a camera's frames: frame k is captured at k /
                    # fps, whenever the reader gets to it (a late decode is latency).
                    due = start + k / self._pace
                    if self._stop.wait(max(0.0, due - time.monotonic())):
                        break
                    stamps = due, start_unix_us + round(k * 1e6 / self._pace)
                elif self._stop.is_set():
                    break
                else:
                    stamps = time.monotonic(), time.time_ns() // 1000
                frame = CapturedFrame(k, name, *stamps, bgr, problem)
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
