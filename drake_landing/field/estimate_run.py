"""The estimate command's loop: frames in (a recording, or live video newest first), each
pose handed to a sink (a MAVLink link) as soon as it is known, then poses.csv and the
annotated frames written by a second thread, off the path from capture to send.

A frame that cannot be used (unreadable, corrupt, of another size than the calibration, of a
format the detector does not take, or one the estimator fails on) is a poses.csv row with
its reason and the run goes on; only a first decoded frame of another size than the
calibration stops it (the calibration is another camera's). Whatever ends the run (its end,
Ctrl-C, an error) leaves poses.csv complete and summary.json written."""
from __future__ import annotations

import csv
import json
import queue
import signal
import sys
import threading
import time
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import cv2
import numpy as np
from tqdm import tqdm

from drake_landing.camera.calibration_file import CalibrationError, read_calibration
from drake_landing.cue_pose.layout import CuePoseVector
from drake_landing.field.footage import (
    ADVICE,
    FRAME_PROBLEMS,
    POSE_COLUMNS,
    EstimateError,
    Footage,
    OfflineEstimator,
    PoseSink,
    annotate,
    estimator_setup,
    frame_reason,
    open_footage,
    pose_row,
    usable_image,
)
from drake_landing.field.live import (
    CapturedFrame,
    LiveSource,
    SourceError,
    capture_frames,
    open_capture,
    source_kind,
)

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario

QUEUE_FRAMES = 4  # frames the writer may lag behind before the estimate waits for it


def offline_frames(footage: Footage) -> Iterator[CapturedFrame]:
    """A recording's frames stamped with their time in it (capture_s k / fps)."""
    for k, (name, image, problem) in enumerate(footage.frames):
        t = k / footage.fps
        yield CapturedFrame(k, name, t, round(t * 1e6), image, problem)


def open_frames(source: str | Path, fps: float | None, live: bool
                ) -> tuple[Iterator[CapturedFrame], float, int, bool, LiveSource | None]:
    """(frames, fps, count, is_video, live source) of a device, a stream or a path; a path
    played live with live (at fps or its own rate)."""
    kind = source_kind(str(source))
    if kind == "path":
        footage = open_footage(source, fps)
        if not live:
            return offline_frames(footage), footage.fps, footage.count, footage.is_video, None
        stream = LiveSource(footage.frames, footage.fps)
        return stream, footage.fps, footage.count, footage.is_video, stream
    capture, rate = open_capture(str(source))
    stream = LiveSource(capture_frames(capture, reopen=lambda: open_capture(str(source))))
    return stream, fps or rate or 30.0, 0, True, stream


class _Annotations:
    """The annotated frames: a video (annotated.mp4) or a folder of images."""

    def __init__(self, output_dir: Path, is_video: bool, fps: float):
        self.path = output_dir / ("annotated.mp4" if is_video else "annotated")
        self._video, self._fps, self._writer = is_video, fps, None
        if not is_video:
            self.path.mkdir(exist_ok=True)

    def write(self, image: np.ndarray, name: str) -> None:
        if not self._video:
            cv2.imwrite(str(self.path / (Path(name).stem + ".png")), image)
            return
        if self._writer is None:
            self._writer = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*"mp4v"),
                                           self._fps, (image.shape[1], image.shape[0]))
        self._writer.write(image)

    def close(self) -> None:
        if self._writer is not None:
            self._writer.release()


@dataclass
class _Estimated:
    """A frame's estimate, handed from the estimating thread to the writer."""
    frame: CapturedFrame
    t: float
    shown: np.ndarray | None  # None: the frame could not be used (problem says why)
    raw: np.ndarray | None
    points: np.ndarray | None
    attitude: np.ndarray | None
    extra: list
    latency_s: float | None = None  # capture to send (a live source's frames)
    problem: str = ""
    bgr: np.ndarray | None = None  # the frame as the estimator took it


class _RowWriter:
    """Writes poses.csv rows (with each refused frame's reason, which takes a search) and
    the annotated frames in a thread of its own, in the frames' order; close() waits for
    the last."""

    def __init__(self, path: Path, columns: tuple, offline: OfflineEstimator, level: bool,
                 annotations: _Annotations | None, flush: bool):
        self.rows = self.valid = 0
        self.reasons: list[str] = []
        self.first_error = ""
        self._file = path.open("w", newline="")
        self._csv = csv.writer(self._file)
        self._csv.writerow(columns)
        self._offline, self._level, self._annotations = offline, level, annotations
        self._flush = flush
        self._queue: queue.Queue = queue.Queue(maxsize=QUEUE_FRAMES)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="poses-writer", daemon=True)
        self._thread.start()

    def put(self, item: _Estimated) -> None:
        if self._error is not None:
            raise self._error
        self._queue.put(item)

    def close(self) -> None:
        self._queue.put(None)
        self._thread.join()
        self._file.close()
        if self._annotations is not None:
            self._annotations.close()
        if self._error is not None:
            raise self._error

    def _run(self) -> None:
        while (item := self._queue.get()) is not None:
            if self._error is None:
                try:
                    self._write(item)
                except BaseException as e:  # raised in the estimating thread
                    self._error = e

    def _write(self, e: _Estimated) -> None:
        k, name, level = e.frame.index, e.frame.name, self._level
        if e.shown is None:  # a frame that cannot be used: no measurement
            self.reasons.append(e.problem)
            row = pose_row(k, name, e.t, np.zeros(CuePoseVector.size), np.zeros(2), level, False,
                           e.problem)
        else:
            valid = CuePoseVector(e.shown).valid > 0.5
            reason = "" if valid else self._reason(e)
            if not valid:
                self.reasons.append(reason)
            self.valid += int(valid)
            row = pose_row(k, name, e.t, e.shown, e.attitude, level, True, reason)
            if self._annotations is not None:
                self._annotations.write(annotate(e.bgr, e.shown, e.points, e.attitude,
                                                 self._offline.setup, e.t, level), name)
        latency = "" if e.latency_s is None else f"{1000.0 * e.latency_s:.3f}"
        self._csv.writerow(row + [e.frame.capture_unix_us, latency] + e.extra)
        if self._flush:  # a live run's rows are on disk as they come
            self._file.flush()
        self.rows += 1

    def _reason(self, e: _Estimated) -> str:
        try:
            return frame_reason(self._offline.setup, e.bgr, e.raw)
        except Exception as error:  # the reason's own search failed on this frame
            self.first_error = self.first_error or f"{type(error).__name__}: {error}"
            return "error"


class _StopOnCtrlC:
    """For a live source, Ctrl-C (SIGINT) stops the stream between frames, so that every
    frame estimated is written (a recording stops by KeyboardInterrupt)."""

    def __init__(self, stream: LiveSource | None):
        self.stream, self.requested, self._previous = stream, False, None

    def __enter__(self):
        if self.stream is not None and threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, signum, frame):
        self.requested = True
        self.stream.stop()

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
        return False


def estimate_footage(input_path: Path | str, calibration: Path, output_dir: Path,
        scenario: Scenario, filtered: bool = True, fps: float | None = None,
        annotate_frames: bool = True, quiet: bool = False, live: bool = False,
        sink: PoseSink | None = None, notes: dict | None = None) -> dict:
    """Estimates the cue's pose in every frame (live: in the newest frame as they come);
    writes poses.csv, the annotated frames and summary.json, however the run ends; sink
    (e.g. a MAVLink link, closed at the end) gets each pose and adds its columns; notes
    are added to the summary. Returns the summary: {frames, valid, fps, dropped, live,
    interrupted, poses_csv, annotated, reject_reasons, unusable_frames, error; live:
    latency_ms (capture to the pose handed on: p50, p95, max), first_pose_s,
    processed_fps; and the sink's}; raises EstimateError (the summary written) for a run
    that cannot be made or that found no cue."""
    try:
        calib = read_calibration(calibration)
    except CalibrationError as e:
        raise EstimateError(str(e)) from None
    try:
        frames, rate, count, is_video, stream = open_frames(input_path, fps, live)
    except SourceError as e:
        raise EstimateError(str(e)) from None
    offline = OfflineEstimator(estimator_setup(scenario, calib, rate))
    output_dir.mkdir(parents=True, exist_ok=True)
    columns = POSE_COLUMNS + ("capture_time_us", "latency_ms") + (sink.columns if sink else ())
    annotations = _Annotations(output_dir, is_video, rate) if annotate_frames else None
    writer = _RowWriter(output_dir / "poses.csv", columns, offline,
                        scenario.estimator.level_camera, annotations,
                        flush=stream is not None)
    loop = _Loop(offline, filtered, sink, live=stream is not None)
    error: EstimateError | None = None
    try:
        _run_frames(frames, stream, loop, writer, quiet, count)
    except EstimateError as e:
        error = e
    except Exception as e:  # an error of the machine's (disk, memory): the run ends here
        error = EstimateError(f"the estimate stopped at frame {writer.rows}: "
                              f"{type(e).__name__}: {e}")
    finally:
        if sink is not None and hasattr(sink, "close"):
            sink.close()
    summary = _summary(writer, loop, stream, rate, output_dir, annotations, sink, notes)
    if error is None and summary["valid"] == 0 and not (
            stream is not None and (loop.interrupted or summary["frames"] == 0)):
        error = EstimateError(_no_cue_message(scenario, summary["frames"], writer.reasons))
    summary["error"] = None if error is None else str(error)
    (output_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if error is not None:
        raise error
    return summary


def _run_frames(frames, stream, loop, writer, quiet: bool, count: int) -> None:
    """Estimates every frame and hands it to the writer (closed at the end, whatever ends
    the loop; Ctrl-C ends it as the stream's end does)."""
    progress = tqdm(total=count or None, desc="frames", unit="frame", disable=quiet,
                    file=sys.stderr, leave=False)
    stop = _StopOnCtrlC(stream)
    try:
        with stop:
            for frame in frames:
                writer.put(loop.estimate(frame))
                progress.update(1)
    except KeyboardInterrupt:  # Ctrl-C: the frames estimated so far are written
        loop.interrupted = True
    finally:
        if stream is not None:
            stream.close()
        progress.close()
        writer.close()
        loop.interrupted = loop.interrupted or stop.requested


def _summary(writer, loop, stream, rate, output_dir, annotations, sink, notes) -> dict:
    reasons = Counter(writer.reasons)
    summary = {"frames": writer.rows, "valid": writer.valid, "fps": rate,
               "dropped": stream.dropped if stream else 0, "live": stream is not None,
               "interrupted": loop.interrupted, "poses_csv": str(output_dir / "poses.csv"),
               "annotated": None if annotations is None else str(annotations.path),
               "reject_reasons": dict(sorted(reasons.items())),
               "unusable_frames": sum(reasons[r] for r in FRAME_PROBLEMS),
               "first_frame_error": loop.first_error or writer.first_error or None}
    if stream is not None and loop.latencies:  # a recording has no capture times
        ms = 1000.0 * np.asarray(loop.latencies)
        summary["latency_ms"] = {"p50": float(np.percentile(ms, 50)),
                                 "p95": float(np.percentile(ms, 95)), "max": float(ms.max())}
        summary["first_pose_s"] = loop.first_pose_s
        summary["processed_fps"] = writer.rows / max(1e-9, time.monotonic() - loop.t0)
    if sink is not None:
        summary.update(sink.summary())
    summary.update(notes or {})
    return summary


class _Loop:
    """The per-frame path: each frame checked, estimated and handed to the sink at once;
    the capture-to-send latencies and the first pose's time, from the first frame's
    capture."""

    def __init__(self, offline: OfflineEstimator, filtered: bool, sink, live: bool):
        self.offline, self.filtered, self.sink, self.live = offline, filtered, sink, live
        self.latencies: list[float] = []
        self.t0: float | None = None
        self.first_pose_s: float | None = None
        self.first_error = ""
        self.interrupted = False
        self._decoded = False  # a frame of the source has been decoded

    def estimate(self, frame: CapturedFrame) -> _Estimated:
        if self.t0 is None:
            self.t0 = frame.capture_s
        t = frame.capture_s - self.t0
        setup = self.offline.setup
        bgr, problem = (None, frame.problem) if frame.problem else \
            usable_image(frame.bgr, setup.width, setup.height)
        if problem == "frame_size" and not self._decoded:
            h, w = frame.bgr.shape[:2]
            raise EstimateError(f"frame {frame.index} is {w}x{h} but the calibration is for "
                                f"{setup.width}x{setup.height} (calibrate at the footage's "
                                "resolution)")
        self._decoded = self._decoded or frame.bgr is not None
        if bgr is not None:
            try:
                return self._estimated(frame, t, bgr)
            except Exception as e:  # a frame the estimator fails on: a row, not the end
                self.first_error = self.first_error or f"{type(e).__name__}: {e}"
                problem = "error"
        extra = self._send(frame, None, None)
        self.latencies.append(time.monotonic() - frame.capture_s)
        return _Estimated(frame, t, None, None, None, None, extra, self._latency(),
                          problem)

    def _estimated(self, frame: CapturedFrame, t: float, bgr: np.ndarray) -> _Estimated:
        pose, raw, points, attitude = self.offline.step(bgr, t)
        shown = pose if self.filtered else raw
        valid = CuePoseVector(shown).valid > 0.5
        extra = self._send(frame, shown if valid else None, attitude)
        handed_on_s = time.monotonic()
        self.latencies.append(handed_on_s - frame.capture_s)
        if valid and self.first_pose_s is None:
            self.first_pose_s = handed_on_s - self.t0
        return _Estimated(frame, t, shown, raw, points, attitude, extra, self._latency(),
                          bgr=bgr)

    def _send(self, frame: CapturedFrame, pose, attitude) -> list:
        if self.sink is None:
            return []
        # A recording's frames are matched to the vehicle as they are estimated.
        vehicle_time_s = frame.capture_s if self.live else time.monotonic()
        return self.sink.send(frame, pose, attitude, vehicle_time_s)

    def _latency(self) -> float | None:
        return self.latencies[-1] if self.live else None


def _no_cue_message(scenario: Scenario, n: int, reasons: list) -> str:
    cue = scenario.cue
    common = max(set(reasons), key=reasons.count) if reasons else "not_found"
    return (f"no cue ({cue.kind}, {cue.cols}x{cue.rows} squares of "
            f"{cue.square_m * 1000:g} mm) found in any of the {n} frames: "
            f"{reasons.count(common)} refused as {common} (poses.csv reject_reason); "
            f"{ADVICE.get(common, 'check --board')}")
