"""The field tools under what the field brings: frames and streams that break in every way,
telemetry that is garbage, broken, non-finite, out of order, from a rebooted autopilot, or
that stops. No traceback; the good frames' poses are a clean run's; no valid target from
bad or stale telemetry; the link and the run survive."""

from __future__ import annotations

import json
import math
import os
import shutil
import socket
import threading
import time

import cv2
import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from run_cache import built_once

from drake_landing.camera.calibration_file import (
    CameraCalibration,
    read_calibration,
    write_calibration,
)
from drake_landing.cli import calibrate as calibrate_cli
from drake_landing.cli import estimate as estimate_cli
from drake_landing.common.library_messages import LibraryMessages
from drake_landing.cue_pose import pose as pnp
from drake_landing.field import live
from drake_landing.field.footage import usable_image
from drake_landing.mavlink import telemetry as tm
from drake_landing.studies.board_views import BoardViewRenderer
from drake_landing.studies.footage import read_rows

os.environ.setdefault("MAVLINK20", "1")
K = np.array([[930.0, 0.0, 640.0], [0.0, 930.0, 360.0], [0.0, 0.0, 1.0]])
DISTANCES_M = np.linspace(6.0, 3.0, 8)
POSE_COLUMNS = ("fwd", "side", "vert", "yaw", "reprojection_error_px")


def _render_frames(folder):
    renderer = BoardViewRenderer((3, 3), 0.12, K, 1280, 720)  # the paper's cue
    R_QC = pnp.rotation_from_yaw_pitch_roll(math.radians(3.0), 0.0, 0.0)
    (folder / "clean").mkdir()
    for i, d in enumerate(DISTANCES_M):
        rgb = renderer.render(RigidTransform(RotationMatrix(R_QC), [-0.3, -0.4, -d]))
        cv2.imwrite(str(folder / "clean" / f"f{i:02d}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    write_calibration(folder / "cam.yaml", CameraCalibration(1280, 720, K, np.zeros(5), 0.0))


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    return built_once(tmp_path_factory, "field_frames", _render_frames)


def estimate(args, capsys):
    code = estimate_cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def run_folder(folder, calib, out, capsys, *extra):
    return estimate([folder, "--calibration", calib, "--no-filter", "--no-annotated",
                     "--quiet", "--output", out, *extra], capsys)


def broken_folder(frames, tmp_path):
    """The clean frames with, between them, every way an image file breaks (those that
    reach the estimator after the last clean frame, so that none changes its tracking)."""
    folder = tmp_path / "broken"
    shutil.copytree(frames / "clean", folder)
    good = cv2.imread(str(frames / "clean" / "f00.png"))
    jpeg = cv2.imencode(".jpg", good)[1].tobytes()
    (folder / "f00a_truncated.jpg").write_bytes(jpeg[:len(jpeg) // 2])  # cut short
    (folder / "f01a_empty.png").write_bytes(b"")
    (folder / "f02a_text.png").write_text("not an image\n")
    cv2.imwrite(str(folder / "f03a_small.png"), cv2.resize(good, (640, 360)))  # other size
    garbage = bytearray(jpeg)
    garbage[200:4000] = np.random.default_rng(0).integers(0, 256, 3800, np.uint8).tobytes()
    (folder / "f99a_garbled.jpg").write_bytes(bytes(garbage))  # decodes, damaged
    cv2.imwrite(str(folder / "f99b_grey.png"), cv2.cvtColor(good, cv2.COLOR_BGR2GRAY))
    return folder


# --------------------------------------------------------------------------------------------
# Frames.


def test_bad_frames_are_rows_and_the_good_ones_are_a_clean_runs(frames, tmp_path, capsys):
    folder = broken_folder(frames, tmp_path)
    assert run_folder(frames / "clean", frames / "cam.yaml", tmp_path / "clean", capsys)[0] == 0
    code, out, err = run_folder(folder, frames / "cam.yaml", tmp_path / "out", capsys)
    assert code == 0, err
    assert err == ""  # neither a traceback nor libjpeg's "Premature end of JPEG file"
    rows = {r["file"]: r for r in read_rows(tmp_path / "out" / "poses.csv")}
    assert len(rows) == 8 + 6
    assert rows["f00a_truncated.jpg"]["reject_reason"] == "corrupt"
    assert rows["f01a_empty.png"]["reject_reason"] == "unreadable"
    assert rows["f02a_text.png"]["reject_reason"] == "unreadable"
    assert rows["f03a_small.png"]["reject_reason"] == "frame_size"
    assert rows["f99b_grey.png"]["valid"] == "1"  # a grey image is a frame like another
    for clean in read_rows(tmp_path / "clean" / "poses.csv"):
        assert clean["valid"] == "1"
        assert [rows[clean["file"]][c] for c in POSE_COLUMNS] == [clean[c] for c in
                                                                  POSE_COLUMNS]
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["reject_reasons"]["frame_size"] == 1
    # (the garbled JPEG: unreadable where libjpeg gives up on it, else a frame like another)
    garbled = rows["f99a_garbled.jpg"]["reject_reason"] == "unreadable"
    assert summary["reject_reasons"]["unreadable"] == 2 + garbled
    assert summary["unusable_frames"] >= 4 and summary["error"] is None
    assert summary["library_messages"]["count"] >= 1  # libjpeg's, on the garbled JPEG


def test_a_first_frame_of_another_size_stops_the_run_with_one_line(frames, tmp_path, capsys):
    folder = tmp_path / "small_first"
    shutil.copytree(frames / "clean", folder)
    good = cv2.imread(str(frames / "clean" / "f00.png"))
    cv2.imwrite(str(folder / "a_first.png"), cv2.resize(good, (640, 360)))
    (folder / "a0_unreadable.png").write_text("x")  # before it: a row, not the stop
    code, _, err = run_folder(folder, frames / "cam.yaml", tmp_path / "out", capsys)
    assert code == 2 and err.count("\n") == 1 and "640x360" in err and "1280x720" in err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert "640x360" in summary["error"] and summary["frames"] == 1
    assert [r["reject_reason"] for r in read_rows(tmp_path / "out" / "poses.csv")] == [
        "unreadable"]


def test_a_stream_that_changes_resolution_goes_on(frames, tmp_path, capsys):
    folder = tmp_path / "resized"
    shutil.copytree(frames / "clean", folder)
    for name in ("f03.png", "f04.png"):  # the stream drops to 960 x 540 for two frames
        image = cv2.imread(str(folder / name))
        cv2.imwrite(str(folder / name), cv2.resize(image, (960, 540)))
    code, _, err = run_folder(folder, frames / "cam.yaml", tmp_path / "out", capsys,
                              "--live", "--fps", "4")
    assert code == 0, err
    rows = read_rows(tmp_path / "out" / "poses.csv")
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert len(rows) + summary["dropped"] == 8
    assert [r["file"] for r in rows if r["reject_reason"] == "frame_size"] == [
        "f03.png", "f04.png"][:summary["reject_reasons"].get("frame_size", 0)]
    assert sum(r["valid"] == "1" for r in rows) >= len(rows) - 2


def test_a_frame_the_estimator_fails_on_is_a_row(frames, tmp_path, capsys, monkeypatch):
    from drake_landing.field import footage
    step = footage.OfflineEstimator.step
    calls = []

    def failing(self, bgr, t=None):
        calls.append(t)
        if len(calls) == 3:
            raise MemoryError("the frame's buffer")
        return step(self, bgr, t)

    monkeypatch.setattr(footage.OfflineEstimator, "step", failing)
    code, _, err = run_folder(frames / "clean", frames / "cam.yaml", tmp_path, capsys)
    assert code == 0 and err == ""
    rows = read_rows(tmp_path / "poses.csv")
    assert [r["reject_reason"] for r in rows].count("error") == 1 and len(rows) == 8
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["first_frame_error"] == "MemoryError: the frame's buffer"


@pytest.mark.parametrize("image, problem", [
    (None, "unreadable"),
    (np.zeros((720, 1280), np.uint16), "unsupported_format"),
    (np.zeros((720, 1280, 3), np.float32), "unsupported_format"),
    (np.zeros((720, 1280, 2), np.uint8), "unsupported_format"),
    (np.zeros((720, 1279, 3), np.uint8), "frame_size"),
    (np.zeros((720, 1280, 4), np.uint8), ""),
    (np.zeros((720, 1280, 1), np.uint8), ""),
])
def test_frames_of_another_format_are_refused_by_name(image, problem):
    bgr, reason = usable_image(image, 1280, 720)
    assert reason == problem
    assert (bgr is None) == bool(problem) and (bgr is None or bgr.shape == (720, 1280, 3))


def test_a_broken_video_is_read_past_its_damage(frames, tmp_path, capsys):
    """An MJPEG video with one frame's bytes garbled and another's cut out: FFmpeg's own
    complaints stay off the terminal, every other frame gives its pose."""
    path = tmp_path / "flight.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, (1280, 720))
    images = [cv2.imread(str(f)) for f in sorted((frames / "clean").glob("*.png"))]
    for image in images:
        writer.write(image)
    writer.release()
    data = bytearray(path.read_bytes())
    starts = [i for i in range(len(data) - 1) if data[i:i + 4] == b"00dc"][1:]  # frames
    third = starts[2]
    data[third + 600:third + 5000] = bytes(4400)  # a frame's scan garbled
    path.write_bytes(bytes(data))
    code, _, err = estimate([path, "--calibration", frames / "cam.yaml", "--no-filter",
                             "--no-annotated", "--quiet", "--output", tmp_path / "out"], capsys)
    assert code == 0 and err == "", err
    rows = read_rows(tmp_path / "out" / "poses.csv")
    assert len(rows) >= 7 and sum(r["valid"] == "1" for r in rows) >= 7


def test_a_video_that_does_not_open_is_one_line_and_no_ffmpeg(frames, tmp_path, capsys):
    path = tmp_path / "cut.mp4"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 10, (1280, 720))
    for f in sorted((frames / "clean").glob("*.png")):
        writer.write(cv2.imread(str(f)))
    writer.release()
    path.write_bytes(path.read_bytes()[:len(path.read_bytes()) // 2])  # no moov atom
    code, _, err = estimate([path, "--calibration", frames / "cam.yaml", "--quiet",
                             "--output", tmp_path / "out"], capsys)
    assert code == 2 and err.count("\n") == 1 and err.startswith("error: "), err


def test_calibrate_keeps_libjpegs_lines_off_the_terminal(tmp_path, capfd):
    """A damaged photograph and one cut short among OpenCV's: libjpeg's complaints only with
    --verbose; the cut one refused as corrupt."""
    folder = tmp_path / "views"
    shutil.copytree(SAMPLE_PHOTOS, folder, ignore=shutil.ignore_patterns("*.md"))
    data = bytearray((folder / "left01.jpg").read_bytes())
    data[len(data) // 2:len(data) // 2 + 200] = bytes(range(200))
    (folder / "left01.jpg").write_bytes(bytes(data))
    short = (folder / "left02.jpg").read_bytes()
    (folder / "left02.jpg").write_bytes(short[:len(short) // 2])
    args = [str(folder), "--board", "9x6", "--square-mm", "25", "--output",
            str(tmp_path / "cam.yaml"), "--quiet"]
    assert calibrate_cli.main(args) == 0
    out, err = capfd.readouterr()
    assert err == "", err
    calib = read_calibration(tmp_path / "cam.yaml")
    assert dict(zip(calib.rejected_views, calib.rejection_reasons))["left02.jpg"] == \
        "corrupt image"
    assert calibrate_cli.main([*args, "--verbose"]) == 0
    assert "JPEG" in capfd.readouterr().err


def test_calibrate_refuses_an_unwritable_output_before_reading_a_view(capfd, monkeypatch):
    """A bad --output is one line and exit 2 at once, not after every view is read."""
    read = []
    monkeypatch.setattr(calibrate_cli, "read_image",
                        lambda path: read.append(path) or (None, "unreadable"))
    assert calibrate_cli.main([str(SAMPLE_PHOTOS), "--board", "9x6", "--square-mm", "25",
                               "--output", "cam.txt"]) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert err == ["error: --output must end in .yaml, .yml, .xml or .json (OpenCV "
                   "FileStorage), got 'cam.txt'"]
    assert read == []

def test_library_messages_are_caught_at_the_descriptor_and_given_back(capfd):
    with LibraryMessages() as caught:
        os.write(2, b"Premature end of JPEG file\n")  # as a C library writes it
        print("error: ours", file=__import__("sys").stderr)
    assert capfd.readouterr().err == "error: ours\n"
    assert caught.count == 1 and caught.lines == ["Premature end of JPEG file"]
    with LibraryMessages(passthrough=True):
        os.write(2, b"shown\n")
    assert capfd.readouterr().err == "shown\n"


class _FakeCapture:
    """A cv2.VideoCapture of a live source: frames, then failures (the stream gone)."""

    def __init__(self, frames, fail_after):
        self.frames, self.fail_after, self.reads = frames, fail_after, 0

    def read(self):
        self.reads += 1
        if self.reads > self.fail_after:
            return False, None
        return True, self.frames

    def get(self, prop):
        return 0.0  # a live source: no length

    def release(self):
        pass


def test_a_stream_that_drops_is_opened_again(monkeypatch):
    monkeypatch.setattr(live, "RECONNECT_PERIOD_S", 0.01)
    monkeypatch.setattr(live, "RECONNECT_FOR_S", 0.3)
    image = np.zeros((4, 4, 3), np.uint8)
    opened = []

    def reopen():
        opened.append(time.monotonic())
        if len(opened) < 3:
            raise live.SourceError("not yet")  # the camera rebooting
        if len(opened) == 3:
            return _FakeCapture(image, 2), 30.0
        raise live.SourceError("gone for good")

    got = list(live.capture_frames(_FakeCapture(image, 3), reopen=reopen))
    assert len(got) == 3 + 2 and all(problem == "" for _, _, problem in got)
    assert len(opened) >= 4  # back after two tries; then gone until RECONNECT_FOR_S


# --------------------------------------------------------------------------------------------
# Telemetry (the pure part).


def test_telemetry_refuses_what_no_vehicle_sends():
    t = tm.Telemetry()
    nan, inf = math.nan, math.inf
    assert not t.add_attitude(1000, nan, 0.0, 0.0, (0, 0, 0), 1.0)
    assert not t.add_attitude(1000, 0.0, inf, 0.0, (0, 0, 0), 1.0)
    assert not t.add_attitude(1000, 0.0, 0.0, 0.0, (0, nan, 0), 1.0)
    assert not t.add_attitude(1000, 7.0, 0.0, 0.0, (0, 0, 0), 1.0)  # roll 7 rad
    assert not t.add_attitude(1000, 0.0, 0.0, 0.0, (90.0, 0, 0), 1.0)  # 5000 deg/s
    assert not t.add_position(1000, (nan, 0, 0), (0, 0, 0), 1.0)
    assert not t.add_position(1000, (0, 0, 0), (0, 0, 1e4), 1.0)
    assert t.vehicle_at(1.0) is None
    assert t.stats.refused == {"non_finite": 4, "out_of_range": 3}


def test_telemetry_is_matched_to_the_capture_by_the_autopilots_clock():
    """The autopilot booted 100 s before this computer's clock's zero; its messages arrive
    2-12 ms after they are stamped, out of order now and then. The yaw at an instant between
    samples is the truth's (turning at 0.5 rad/s), within the smallest delay's worth."""
    t = tm.Telemetry()
    rng = np.random.default_rng(1)
    boot = -100.0
    stamps = np.arange(0.0, 1.0, 0.02) + 100.0
    arrivals = stamps + boot + rng.uniform(0.002, 0.012, len(stamps))
    order = np.argsort(arrivals + np.where(np.arange(len(stamps)) % 7 == 3, 0.03, 0.0))
    for i in order:  # a datagram now and then overtaken by the next
        assert t.add_attitude(int(round(stamps[i] * 1000)), 0.0, 0.0, 0.5 * (stamps[i] - 100),
                              (0.0, 0.0, 0.5), arrivals[i] + 0.03 * (i % 7 == 3))
    state = t.vehicle_at(0.505)  # local time: 100.505 s of the autopilot's
    assert state.yaw == pytest.approx(0.5 * 0.505, abs=0.5 * 0.003)
    assert state.attitude_age_s < 0.02
    # Past the newest sample the rates carry the attitude on, and its age grows.
    later = t.vehicle_at(1.2)
    assert later.yaw == pytest.approx(0.5 * 1.2, abs=0.5 * 0.003)
    assert later.attitude_age_s == pytest.approx(1.2 - 0.98, abs=0.003)


def test_a_stamp_from_the_future_or_a_reboot():
    t = tm.Telemetry()
    for k in range(20):
        t.add_attitude(5000 + 20 * k, 0.0, 0.0, 0.1, (0, 0, 0), 10.0 + 0.02 * k)
    # One garbage stamp an hour ahead: refused, the map unchanged.
    assert not t.add_attitude(5000 + 3_600_000, 0.0, 0.0, 2.0, (0, 0, 0), 10.41)
    assert t.vehicle_at(10.4).yaw == pytest.approx(0.1)
    # The autopilot reboots: its clock starts again at 0; three messages in a row agree.
    results = [t.add_attitude(20 * k, 0.0, 0.0, -0.3, (0, 0, 0), 20.0 + 0.02 * k)
               for k in range(4)]
    assert results == [False, False, True, True] and t.stats.clock_resets == 1
    assert t.vehicle_at(20.07).yaw == pytest.approx(-0.3)
    assert t.stats.refused["clock_mismatch"] == 3


def test_round_trips_set_the_clock_when_the_autopilot_answers():
    clock = tm.ClockMap()
    clock.observe_one_way(50.0, 10.03)  # delayed 30 ms
    assert clock.offset_s == pytest.approx(-39.97)
    clock.observe_round_trip(10.100, 50.0705, 10.102)  # 2 ms there and back
    assert clock.source == "timesync" and clock.offset_s == pytest.approx(-39.9695)


# --------------------------------------------------------------------------------------------
# Telemetry through the link, from a fake autopilot on loopback.


mavutil = pytest.importorskip("pymavlink.mavutil")


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class FakeAutopilot:
    """A PX4-like autopilot on loopback (udpin): streams ATTITUDE at 100 Hz and
    LOCAL_POSITION_NED at 30 Hz stamped by its boot clock once the link has written to it;
    behaviour(k) may change what it sends: "ok", "nan", "silent", "garbage"."""

    def __init__(self, port: int, behaviour=lambda k: "ok"):
        self.conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}",
                                               source_system=1, source_component=1)
        self.boot, self.behaviour = time.monotonic() - 30.0, behaviour
        self.next_heartbeat = 0.0
        self.received, self.stop_event = [], threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        k = 0
        while not self.stop_event.is_set():
            while (msg := self.conn.recv_match(blocking=False)) is not None:
                self.received.append(msg)
                if msg.get_type() == "TIMESYNC" and msg.tc1 == 0:  # answer the link's
                    self.conn.mav.timesync_send(int((time.monotonic() - self.boot) * 1e9),
                                                msg.ts1)
            if self.received:
                self._send(k, self.behaviour(k))
                k += 1
            time.sleep(0.01)

    def _send(self, k: int, what: str):
        stamp = int(1000 * (time.monotonic() - self.boot))
        mav = self.conn.mav
        if time.monotonic() >= self.next_heartbeat:  # a quadrotor flying PX4
            self.next_heartbeat = time.monotonic() + 1.0
            mav.heartbeat_send(2, 12, 0, 0, 4)
        if what == "silent":
            return
        if what == "garbage":
            self.conn.write(bytes(np.random.default_rng(k).integers(0, 256, 64, np.uint8)))
            self.conn.write(b"\xfd\x1c\x00\x00")  # a packet's start, cut off
            return
        roll = math.nan if what == "nan" else 0.0
        mav.attitude_send(stamp, roll, 0.0, math.radians(90.0), 0.0, 0.0, 0.0)
        if k % 3 == 0:
            mav.local_position_ned_send(stamp, 10.0, 5.0, -3.0, 0.0, 0.0, 0.0)
        if k % 10 == 0:  # PX4 asks the companion's time as well
            mav.timesync_send(0, stamp * 1_000_000)

    def stop(self):
        self.stop_event.set()
        self.thread.join()
        self.conn.close()

    def of(self, kind):
        return [m for m in self.received if m.get_type() == kind]


def live_local_ned(frames, tmp_path, capsys, behaviour, fps=4):
    port = free_port()
    autopilot = FakeAutopilot(port, behaviour)
    try:
        code, _, err = estimate([frames / "clean", "--live", "--fps", fps, "--calibration",
                                 frames / "cam.yaml", "--mavlink", f"udpout:127.0.0.1:{port}",
                                 "--mavlink-frame", "local_ned", "--no-annotated", "--quiet",
                                 "--output", tmp_path], capsys)
    finally:
        time.sleep(0.2)
        autopilot.stop()
    assert code == 0 and err == "", err
    rows = read_rows(tmp_path / "poses.csv")
    targets = autopilot.of("LANDING_TARGET")
    assert len(targets) == len(rows)
    summary = json.loads((tmp_path / "summary.json").read_text())
    return rows, targets, summary, autopilot


@pytest.mark.slow
def test_fresh_telemetry_gives_valid_targets_and_timesync_is_answered(frames, tmp_path,
                                                                      capsys):
    rows, targets, summary, autopilot = live_local_ned(frames, tmp_path, capsys,
                                                       lambda k: "ok")
    valid = [(r, m) for r, m in zip(rows, targets) if m.position_valid]
    assert len(valid) >= len(rows) - 1  # the first frame may come before any telemetry
    assert all(float(r["vehicle_age_ms"]) < 100 for r, _ in valid)
    assert all(m.frame == 1 and m.y > 5.0 for _, m in valid)  # east of the vehicle
    link = summary["mavlink"]
    assert link["timesync_answered"] > 0 and link["clock"] == "timesync"
    answers = [m for m in autopilot.of("TIMESYNC") if m.tc1 != 0]
    assert answers and all(abs(m.tc1 - time.time_ns()) < 60e9 for m in answers)  # Unix ns
    # The streams asked for at once (MAV_CMD_SET_MESSAGE_INTERVAL: ATTITUDE 50 Hz,
    # LOCAL_POSITION_NED 30 Hz), and not again while they come at those rates.
    asked = {(m.param1, round(m.param2)) for m in autopilot.of("COMMAND_LONG")
             if m.command == 511 and (m.target_system, m.target_component) == (1, 1)}
    assert asked == {(30.0, 20000), (32.0, 33333)} and link["stream_requests"] == 2


@pytest.mark.slow
def test_telemetry_that_stops_gives_no_valid_target(frames, tmp_path, capsys):
    """The autopilot streams for half a second, then says nothing: every frame captured
    more than the age limit after its last message goes out with position_valid 0."""
    rows, targets, summary, _ = live_local_ned(
        frames, tmp_path, capsys, lambda k: "ok" if k < 50 else "silent")
    late = [(r, m) for r, m in zip(rows, targets) if int(r["frame"]) >= 4]  # t >= 1 s
    assert late and all(m.position_valid == 0 and r["position_valid"] == "0"
                        for r, m in late)
    assert summary["mavlink"]["stale_vehicle_data"] >= len(late)


@pytest.mark.slow
def test_non_finite_and_garbage_telemetry_never_raise_nor_validate(frames, tmp_path, capsys):
    """NaN attitudes, random bytes and cut-off packets, interleaved: the run and the link
    go on, no target has position_valid 1 (none had a good attitude), all are counted."""
    rows, targets, summary, _ = live_local_ned(
        frames, tmp_path, capsys, lambda k: "nan" if k % 2 else "garbage")
    assert len(rows) == 8 and all(m.position_valid == 0 for m in targets)
    assert sum(r["valid"] == "1" for r in rows) == 8  # the poses themselves are fine
    link = summary["mavlink"]
    assert link["telemetry"]["refused"]["non_finite"] >= 1  # (most lost in the garbage)
    assert link["unreadable"] > 0 and link["landing_targets"] == 8


SAMPLE_PHOTOS = __import__("pathlib").Path(__file__).parent / "data" / "opencv_left"
