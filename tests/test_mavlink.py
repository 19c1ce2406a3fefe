"""Live video in, MAVLink LANDING_TARGET out: the pad's geometry, and what pymavlink's own
parser reads on a loopback listener from the estimate command and the simulator."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import cv2
import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from run_cache import built_once

from drake_landing.camera.calibration_file import CameraCalibration, write_calibration
from drake_landing.cli import estimate as estimate_cli
from drake_landing.cli import simulate
from drake_landing.cue_pose import pose as pnp
from drake_landing.mavlink import target as tgt
from drake_landing.studies.board_views import BoardViewRenderer
from drake_landing.studies.footage import read_rows

os.environ.setdefault("MAVLINK20", "1")  # the listener's pymavlink parses MAVLink 2
mavutil = pytest.importorskip("pymavlink.mavutil")

K = np.array([[930.0, 0.0, 640.0], [0.0, 930.0, 360.0], [0.0, 0.0, 1.0]])
PAD = (-1.0, 0.0, 0.25)  # the shipped platform: the pad 1 m before the board, 0.25 m below
# The approach: the camera left of and above the cue (side, vert > 0), level, yawed 4 deg.
SIDE_M, VERT_M, YAW_DEG = 0.4, 0.5, 4.0
APPROACH_M = np.linspace(6.0, 2.5, 30)
FPS = 30.0
REPEAT = 3  # each rendered view held for three frames: 90 frames, 3 s at 30 frames/s


def free_port(kind=socket.SOCK_DGRAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Listener:
    """A ground station on loopback: pymavlink's udpin connection, every message kept with
    its arrival time; reply(msg) answers each message received (an autopilot's telemetry)."""

    def __init__(self, url: str, reply=None):
        self.conn = mavutil.mavlink_connection(url)
        self.messages, self.bad = [], 0
        self._reply, self._stop = reply, threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.is_set():
            msg = self.conn.recv_match(blocking=True, timeout=0.05)
            if msg is None:
                continue
            if msg.get_type() == "BAD_DATA":
                self.bad += 1
                continue
            self.messages.append((time.monotonic(), msg))
            if self._reply is not None:
                self._reply(self.conn)

    def stop(self):
        # The last datagrams in: until none has arrived for 0.3 s (a loaded machine's
        # receiving thread runs behind the sender), at most 10 s.
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline:
            count = len(self.messages)
            time.sleep(0.3)
            if len(self.messages) == count:
                break
        self._stop.set()
        self._thread.join()
        self.conn.close()
        return self

    def of(self, kind):
        return [m for _, m in self.messages if m.get_type() == kind]


class Autopilot(Listener):
    """A listener that streams, once the estimator has written to it, an autopilot's
    telemetry as PX4's onboard link does: ATTITUDE at 100 Hz and LOCAL_POSITION_NED at
    30 Hz, stamped with its own boot clock (time_boot_ms)."""

    def __init__(self, url: str, attitude: tgt.Attitude):
        self.attitude, self.boot = attitude, time.monotonic() - 12.345  # booted earlier
        super().__init__(url)
        self._streamer = threading.Thread(target=self._stream, daemon=True)
        self._streamer.start()

    def time_boot_ms(self) -> int:
        return int(1000 * (time.monotonic() - self.boot))

    def _stream(self):
        a, k = self.attitude, 0
        while not self._stop.is_set():
            if self.messages:  # udpin answers whoever wrote last
                self.conn.mav.attitude_send(self.time_boot_ms(), a.roll, a.pitch, a.yaw,
                                            0, 0, 0)
                if k % 3 == 0 and a.p_N is not None:
                    self.conn.mav.local_position_ned_send(self.time_boot_ms(), *a.p_N,
                                                          0, 0, 0)
                k += 1
            time.sleep(0.01)

    def stop(self):
        super().stop()
        self._streamer.join()
        return self


# --------------------------------------------------------------------------------------------
# The geometry (pure).


def test_the_pad_ahead_right_and_below_is_positive_x_y_z_in_frd():
    # The camera 5 m behind the board, 0.4 m left of and 0.5 m above its centre.
    t = tgt.landing_target(5.0, 0.4, 0.5, 0.0, 0.0, 0.0, tgt.Mounting(pad_offset_m=PAD))
    np.testing.assert_allclose(t.p, [4.0, 0.4, 0.75], atol=1e-12)
    assert t.distance == pytest.approx(np.linalg.norm(t.p), abs=1e-12)
    # ArduPilot's reading of the angles gives the same line of sight.
    los = np.array([-math.tan(t.angle_y), math.tan(t.angle_x), 1.0])
    np.testing.assert_allclose(los / np.linalg.norm(los), t.p / t.distance, atol=1e-12)
    np.testing.assert_allclose(t.q, [1, 0, 0, 0], atol=1e-12)


def test_the_pads_orientation_is_the_cameras_yaw_the_other_way():
    yaw = math.radians(12.0)
    t = tgt.landing_target(5.0, 0.0, 0.5, yaw, 0.0, 0.0, tgt.Mounting(pad_offset_m=PAD))
    R = tgt.rotation_of(t.q)
    assert math.atan2(R[1, 0], R[0, 0]) == pytest.approx(-yaw, abs=1e-12)
    # The camera turned right sees the pad's centre to its left, at the same distance.
    assert t.p[1] < 0
    assert t.distance == pytest.approx(np.linalg.norm([4.0, 0.0, 0.75]), abs=1e-12)


def test_quaternions_round_trip_near_half_turns():
    rng = np.random.default_rng(5)
    for _ in range(300):
        A = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        A *= np.sign(np.linalg.det(A))
        np.testing.assert_allclose(tgt.rotation_of(tgt.quaternion(A)), A, atol=1e-12)
    for R in (np.diag([1.0, -1, -1]), np.diag([-1.0, 1, -1]), np.diag([-1.0, -1, 1])):
        np.testing.assert_allclose(tgt.rotation_of(tgt.quaternion(R)), R, atol=1e-12)


def test_a_pitched_camera_and_a_level_one_see_the_same_pad():
    """One geometry two ways: a gimballed camera's 4-DoF pose, and a camera fixed 20 deg
    down on the body with its 6-DoF pose (pitch -20 deg relative to the cue); the camera
    0.1 m ahead of and 0.05 m below the vehicle's origin."""
    level = tgt.Mounting(pad_offset_m=PAD, p_BC_m=(0.1, 0.0, 0.05))
    fixed = tgt.Mounting(level=False, pitch_deg=-20.0, pad_offset_m=PAD,
                         p_BC_m=(0.1, 0.0, 0.05))
    for yaw in (0.0, 0.1):
        a = tgt.landing_target(5.0, 0.4, 0.5, yaw, 0.0, 0.0, level)
        b = tgt.landing_target(5.0, 0.4, 0.5, yaw, 0.0, math.radians(-20.0), fixed)
        np.testing.assert_allclose(b.p, a.p, atol=1e-12)
        np.testing.assert_allclose(b.q, a.q, atol=1e-12)
        if yaw == 0.0:
            np.testing.assert_allclose(a.p, [4.1, 0.4, 0.8], atol=1e-12)


def test_frames_follow_the_vehicles_attitude():
    m = tgt.Mounting(pad_offset_m=PAD)
    pose = (5.0, 0.4, 0.5, 0.0, 0.0, 0.0)
    p_L = tgt.landing_target(*pose, m, "local_frd").p
    # Nose 10 deg down, right side 5 deg down: the level camera's vector in the body.
    att = tgt.Attitude(roll=math.radians(5.0), pitch=math.radians(-10.0), yaw=math.pi / 2,
                       p_N=(10.0, 5.0, -3.0))
    body = tgt.landing_target(*pose, m, "body_frd", att)
    np.testing.assert_allclose(att.R_LB @ body.p, p_L, atol=1e-12)
    assert body.p[2] < p_L[2]  # nose down: the pad ahead is less far below the body axis
    # Heading east: the pad ahead is east of the vehicle, the vehicle's position added.
    ned = tgt.landing_target(*pose, m, "local_ned", att)
    np.testing.assert_allclose(ned.p, [10.0 - p_L[1], 5.0 + p_L[0], -3.0 + p_L[2]],
                               atol=1e-12)
    assert ned.distance == pytest.approx(np.linalg.norm(p_L))
    assert tgt.landing_target(*pose, m, "local_ned", None) is None  # needs the attitude


def test_bad_mountings_are_refused():
    with pytest.raises(ValueError, match="pitch must be -90..90"):
        tgt.Mounting(level=False, pitch_deg=120.0)
    with pytest.raises(ValueError, match="pad_offset_m must be three finite numbers"):
        tgt.Mounting(pad_offset_m=(1.0, math.nan, 0.0))


# --------------------------------------------------------------------------------------------
# A rendered approach of known geometry, as a 30 frames/s recording.


def _render_approach(folder):
    renderer = BoardViewRenderer((3, 3), 0.12, K, 1280, 720)  # the paper's cue
    R_QC = pnp.rotation_from_yaw_pitch_roll(math.radians(YAW_DEG), 0.0, 0.0)
    writer = cv2.VideoWriter(str(folder / "approach.avi"), cv2.VideoWriter_fourcc(*"MJPG"),
                             FPS, (1280, 720))
    for d in APPROACH_M:
        p_QC = np.array([-SIDE_M, -VERT_M, -d])
        bgr = cv2.cvtColor(renderer.render(RigidTransform(RotationMatrix(R_QC), p_QC)),
                           cv2.COLOR_RGB2BGR)
        for _ in range(REPEAT):
            writer.write(bgr)
    writer.release()
    write_calibration(folder / "cam.yaml", CameraCalibration(1280, 720, K, np.zeros(5), 0.0))


@pytest.fixture(scope="module")
def approach(tmp_path_factory):
    return built_once(tmp_path_factory, "mavlink_approach", _render_approach)


def truth_of(frame_index: int) -> np.ndarray:
    """The pad from the camera (FRD, level, at the vehicle's origin) in a frame."""
    d = APPROACH_M[frame_index // REPEAT]
    return tgt.landing_target(d, SIDE_M, VERT_M, math.radians(YAW_DEG), 0.0, 0.0,
                              tgt.Mounting(pad_offset_m=PAD)).p


def estimate(args, capsys):
    code = estimate_cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.slow
def test_a_recording_played_live_sends_every_pose_as_pymavlink_reads_it(approach, tmp_path,
                                                                        capsys):
    port = free_port()
    listener = Autopilot(f"udpin:127.0.0.1:{port}", tgt.Attitude())  # level
    code, out, err = estimate([approach / "approach.avi", "--live", "--calibration",
                               approach / "cam.yaml", "--mavlink", f"udpout:127.0.0.1:{port}",
                               "--pad-offset=" + ",".join(map(str, PAD)), "--no-annotated",
                               "--quiet", "--output", tmp_path], capsys)
    listener.stop()
    assert code == 0, err
    summary = json.loads((tmp_path / "summary.json").read_text())
    rows = read_rows(tmp_path / "poses.csv")
    assert listener.bad == 0 and listener.conn.mav.total_receive_errors == 0
    targets = listener.of("LANDING_TARGET")
    # Every frame processed sent one, none lost; the rest were dropped as stale, counted.
    assert len(targets) == len(rows) == summary["mavlink"]["landing_targets"]
    assert len(rows) + summary["dropped"] == len(APPROACH_M) * REPEAT
    assert summary["mavlink"]["errors"] == 0
    valid = 0
    for row, msg in zip(rows, targets):
        assert msg.get_msgbuf()[0] == 0xFD  # MAVLink 2: the position fields are extensions
        assert msg.time_usec == int(row["capture_time_us"])
        # VISION_FIDUCIAL; a valid pose with the vehicle's attitude at its capture
        assert msg.type == 2 and msg.position_valid == int(row["position_valid"] or 0)
        assert row["position_valid"] == ("" if row["valid"] != "1" else row["position_valid"])
        if row["position_valid"] != "1":
            assert (msg.x, msg.y, msg.z) == (0, 0, 0)
            continue
        valid += 1
        assert msg.frame == 12  # MAV_FRAME_BODY_FRD
        p = np.array([float(row[c]) for c in ("target_x", "target_y", "target_z")])
        np.testing.assert_array_equal(np.float32([msg.x, msg.y, msg.z]), np.float32(p))
        assert np.float32(msg.distance) == np.float32(row["target_distance"])
        los = np.array([-math.tan(msg.angle_y), math.tan(msg.angle_x), 1.0])
        np.testing.assert_allclose(los / np.linalg.norm(los), p / np.linalg.norm(p),
                                   atol=1e-5)
        R = tgt.rotation_of(msg.q)
        assert math.atan2(R[1, 0], R[0, 0]) == pytest.approx(-float(row["yaw"]), abs=1e-5)
        # The pad ahead, to the right and below: x, y, z > 0, within 5 cm of the truth.
        assert np.all(p > 0)
        np.testing.assert_allclose(p, truth_of(int(row["frame"])), atol=0.05)
    assert valid >= 0.9 * len(rows)
    # Its pace: the capture times follow the file's 30 frames/s (frame k at k/30 s), no
    # backlog (the newest frame processed within a frame's period or two of its capture).
    first = rows[0]
    for row in rows:
        due_s = (int(row["frame"]) - int(first["frame"])) / FPS
        got_s = (int(row["capture_time_us"]) - int(first["capture_time_us"])) / 1e6
        assert got_s == pytest.approx(due_s, abs=0.02)
    assert summary["latency_ms"]["p50"] < 2 * 1000 / FPS
    heartbeats = listener.of("HEARTBEAT")
    assert len(heartbeats) >= 3 and all(h.type == 18 and h.get_srcComponent() == 191
                                        for h in heartbeats)  # an onboard controller


@pytest.mark.slow
def test_local_ned_uses_the_attitude_and_position_the_autopilot_sends(approach, tmp_path,
                                                                       capsys):
    attitude = tgt.Attitude(roll=0.02, pitch=-0.05, yaw=math.radians(90.0),
                            p_N=(10.0, 5.0, -3.0))
    port = free_port()
    listener = Autopilot(f"udpin:127.0.0.1:{port}", attitude)
    code, _, err = estimate([approach / "approach.avi", "--calibration", approach / "cam.yaml",
                             "--mavlink", f"udpout:127.0.0.1:{port}", "--mavlink-frame",
                             "local_ned", "--no-annotated", "--quiet", "--output", tmp_path,
                             "--fps", "10"], capsys)
    listener.stop()
    assert code == 0, err
    rows, targets = read_rows(tmp_path / "poses.csv"), listener.of("LANDING_TARGET")
    assert len(targets) == len(rows)
    sent = [(r, m) for r, m in zip(rows, targets) if m.position_valid]
    assert len(sent) > 40  # from the first telemetry on
    for row, msg in sent:
        assert msg.frame == 1  # MAV_FRAME_LOCAL_NED
        p = np.array([float(row[c]) for c in ("target_x", "target_y", "target_z")])
        np.testing.assert_array_equal(np.float32([msg.x, msg.y, msg.z]), np.float32(p))
        expected = tgt.landing_target(*(float(row[c]) for c in ("fwd", "side", "vert", "yaw")),
                                      0.0, 0.0, tgt.Mounting(pad_offset_m=PAD), "local_ned",
                                      attitude)
        np.testing.assert_allclose(p, expected.p, atol=1e-4)  # poses.csv's 10 um rounding
        assert msg.y > 5.0  # heading east: the pad east of the vehicle
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["mavlink"]["received"] > 0


@pytest.mark.slow
def test_a_link_with_no_listener_never_stops_the_estimate(approach, tmp_path, capsys):
    port = free_port(socket.SOCK_STREAM)  # nothing listens there
    code, out, err = estimate([approach / "approach.avi", "--calibration",
                               approach / "cam.yaml", "--mavlink", f"tcp:127.0.0.1:{port}",
                               "--no-annotated", "--quiet", "--output", tmp_path], capsys)
    assert code == 0, err
    assert err.count("warning: MAVLink link") == 1 and "refused" in err
    rows = read_rows(tmp_path / "poses.csv")
    assert len(rows) == len(APPROACH_M) * REPEAT
    assert sum(r["valid"] == "1" for r in rows) > 80
    assert all(r["mavlink_sent"] == "0" for r in rows)
    link = json.loads((tmp_path / "summary.json").read_text())["mavlink"]
    assert link["landing_targets"] == 0 and link["errors"] >= len(rows)


def test_a_full_socket_buffer_drops_whole_messages():
    """A TCP peer that stops reading: the messages that do not fit are counted, and what
    it reads afterwards is whole messages (the stream never carries half of one)."""
    from drake_landing.mavlink.link import MavlinkLink
    server = socket.socket()
    server.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # the peer's, inherited
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    link = MavlinkLink(f"tcp:127.0.0.1:{server.getsockname()[1]}", warn=lambda _: None)
    peer, _ = server.accept()
    target = tgt.landing_target(5.0, 0.4, 0.5, 0.0, 0.0, 0.0, tgt.Mounting())
    n = 100_000  # 6 MB: more than the kernel buffers between the two
    sent = sum(link.send_landing_target(k, target, True) for k in range(n))
    assert link.stats.landing_targets_failed > 0
    assert sent + link.stats.landing_targets_failed == n
    link.close()  # a message half sent when the peer stops: counted failed at the close
    sent = link.stats.landing_targets
    assert sent + link.stats.landing_targets_failed == n
    data = b""
    peer.settimeout(1.0)
    while True:
        chunk = peer.recv(1 << 20)
        if not chunk:
            break
        data += chunk
    from pymavlink.dialects.v20 import common
    parser = common.MAVLink(None)
    messages = parser.parse_buffer(data) or []
    assert parser.total_receive_errors == 0
    stamps = [m.time_usec for m in messages if m.get_type() == "LANDING_TARGET"]
    assert len(stamps) == sent and stamps == sorted(stamps)
    peer.close()
    server.close()


def test_the_heartbeat_is_one_a_second_from_an_onboard_computer():
    from drake_landing.mavlink.link import MavlinkLink
    port = free_port()
    listener = Listener(f"udpin:127.0.0.1:{port}")
    link = MavlinkLink(f"udpout:127.0.0.1:{port}")
    time.sleep(3.2)
    link.close()
    listener.stop()
    beats = [(t, m) for t, m in listener.messages if m.get_type() == "HEARTBEAT"]
    assert len(beats) == 4  # at 0, 1, 2 and 3 s
    gaps = np.diff([t for t, _ in beats])
    np.testing.assert_allclose(gaps, 1.0, atol=0.1)
    m = beats[0][1]
    assert (m.type, m.autopilot, m.get_srcSystem(), m.get_srcComponent()) == (18, 8, 1, 191)


@pytest.mark.parametrize("args,message", [
    (["--mavlink", "udpout:localhost"], "needs HOST:PORT"),
    (["--mavlink", "bluetooth:x"], "unknown link"),
    (["--mavlink", "/dev/ttyNOPE0,57600"], "no serial device"),
    (["--mavlink", "/dev/null,fast"], "baud rate must be a positive integer"),
    (["--camera-pitch-deg", "-30", "--level-camera"], "is not level"),
])
def test_bad_links_and_options_exit_2_with_one_line(tmp_path, capsys, args, message):
    calib = tmp_path / "cam.yaml"
    write_calibration(calib, CameraCalibration(1280, 720, K, np.zeros(5), 0.0))
    (tmp_path / "frames").mkdir()
    cv2.imwrite(str(tmp_path / "frames" / "a.png"), np.zeros((720, 1280, 3), np.uint8))
    code, _, err = estimate([tmp_path / "frames", "--calibration", calib, "--output",
                             tmp_path / "out", *args], capsys)
    assert code == 2 and err.count("\n") == 1 and message in err, err


def test_a_malformed_offset_is_an_argument_error(capsys):
    with pytest.raises(SystemExit) as e:
        estimate_cli.main(["x.avi", "--calibration", "c.yaml", "--output", "o",
                           "--pad-offset", "1,2"])
    assert e.value.code == 2 and "three numbers" in capsys.readouterr().err


@pytest.mark.parametrize("source,message", [
    ("7", "cannot open 7"), ("/dev/video97", "no camera device"),
    ("ftp://127.0.0.1/x.avi", "not a stream this estimator reads")])
def test_bad_sources_exit_2_with_one_line(tmp_path, capsys, source, message):
    calib = tmp_path / "cam.yaml"
    write_calibration(calib, CameraCalibration(1280, 720, K, np.zeros(5), 0.0))
    code, _, err = estimate([source, "--calibration", calib, "--output", tmp_path], capsys)
    assert code == 2 and message in err and err.count("\n") == 1, err


@pytest.mark.slow
def test_ctrl_c_ends_a_live_estimate_with_poses_csv_complete(approach, tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "drake_landing.estimate", str(approach / "approach.avi"),
         "--live", "--fps", "10", "--calibration", str(approach / "cam.yaml"), "--quiet",
         "--output", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (tmp_path / "poses.csv").exists() or len(
            (tmp_path / "poses.csv").read_text().splitlines()) < 6:
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["interrupted"] and 5 <= summary["frames"] < len(APPROACH_M) * REPEAT
    rows = read_rows(tmp_path / "poses.csv")
    assert len(rows) == summary["frames"] and all(None not in r.values() for r in rows)
    assert "(interrupted)" in out


@pytest.mark.slow
def test_simulate_streams_a_landing_target_a_tick(tmp_path, capsys):
    port = free_port()
    listener = Listener(f"udpin:127.0.0.1:{port}")
    code = simulate.main(["--set", "camera.kind: keypoints", "--set", "duration_s: 2",
                          "--mavlink", f"udpout:127.0.0.1:{port}", "--no-figures", "--quiet",
                          "--output", str(tmp_path)])
    listener.stop()
    assert code == 0
    arrivals = [t for t, m in listener.messages if m.get_type() == "LANDING_TARGET"]
    targets = listener.of("LANDING_TARGET")
    assert [m.time_usec for m in targets] == [100_000 * k for k in range(21)]
    assert arrivals[-1] - arrivals[0] == pytest.approx(2.0, abs=0.3)  # at real time
    valid = [m for m in targets if m.position_valid]
    assert valid and all(m.frame == 12 and m.distance > 0 for m in valid)
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["mavlink"]["landing_targets"] == 21 and result["mavlink"]["errors"] == 0


@pytest.mark.slow
def test_a_stream_faster_than_the_estimator_never_builds_a_backlog(approach, tmp_path, capsys):
    """The recording served over HTTP on loopback: a stream that delivers frames as fast as
    it downloads. The estimator takes the newest each time; the rest are dropped, counted,
    and no frame waits long for it."""
    import functools
    import http.server
    import socketserver
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(approach))
    handler.log_message = lambda *a: None
    server = socketserver.TCPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        url = f"http://127.0.0.1:{server.server_address[1]}/approach.avi"
        code, out, err = estimate([url, "--calibration", approach / "cam.yaml",
                                   "--no-annotated", "--quiet", "--output", tmp_path], capsys)
    finally:
        server.shutdown()
        server.server_close()
    assert code == 0, err
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["live"] and summary["dropped"] > 0
    assert summary["frames"] + summary["dropped"] == len(APPROACH_M) * REPEAT
    rows = read_rows(tmp_path / "poses.csv")
    assert [int(r["frame"]) for r in rows] == sorted(int(r["frame"]) for r in rows)
    assert summary["latency_ms"]["max"] < 500  # a frame never waits behind a queue


def test_a_serial_port_unplugged_is_counted_not_raised():
    """A pseudo-terminal as the autopilot's serial port, its other end closed mid-run."""
    pytest.importorskip("serial")
    from drake_landing.mavlink.link import MavlinkLink
    master, slave = os.openpty()
    device = os.ttyname(slave)
    warnings = []
    link = MavlinkLink(f"{device},57600", warn=warnings.append)
    target = tgt.landing_target(5.0, 0.4, 0.5, 0.0, 0.0, 0.0, tgt.Mounting())
    assert all(link.send_landing_target(k, target, True) for k in range(5))
    assert len(os.read(master, 4096)) > 0  # the messages came out of the port
    os.close(master)
    os.close(slave)  # unplugged
    results = [link.send_landing_target(k, target, True) for k in range(5, 20)]
    time.sleep(1.5)  # a reopening attempt
    link.close()
    assert not all(results) and link.stats.landing_targets_failed > 0
    assert link.stats.landing_targets + link.stats.landing_targets_failed == 20
    assert len(warnings) == 1 and device in warnings[0]


@pytest.mark.slow
def test_a_camera_fixed_pitched_down_gives_the_pad_in_the_body_frame(tmp_path, capsys):
    """A rendered view from a camera fixed 20 deg nose-down on a level vehicle, 4 m behind
    the board, 0.3 m left of and 0.8 m above its centre; the pitch given by the calibration
    file's mount_pitch_deg (which implies the 6-DoF solve)."""
    renderer = BoardViewRenderer((3, 3), 0.12, K, 1280, 720)
    R_QC = pnp.rotation_from_yaw_pitch_roll(0.0, math.radians(-20.0), 0.0)
    p_QC = np.array([-0.3, -0.8, -4.0])
    (tmp_path / "views").mkdir()
    image = renderer.render(RigidTransform(RotationMatrix(R_QC), p_QC))
    cv2.imwrite(str(tmp_path / "views" / "v0.png"), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    calib = CameraCalibration(1280, 720, K, np.zeros(5), 0.0, mount_pitch_deg=-20.0)
    write_calibration(tmp_path / "cam.yaml", calib)
    code, _, err = estimate([tmp_path / "views", "--calibration", tmp_path / "cam.yaml",
                             "--pad-offset=-1.0,0,0.25", "--no-filter", "--quiet",
                             "--output", tmp_path / "out"], capsys)
    assert code == 0, err
    row = read_rows(tmp_path / "out" / "poses.csv")[0]
    # One view at 4 m: the 6-DoF pitch within a degree (measured 0.6).
    assert float(row["pitch"]) == pytest.approx(math.radians(-20.0), abs=math.radians(1.0))
    p = [float(row[c]) for c in ("target_x", "target_y", "target_z")]
    # Within 3 cm (measured 1.1 cm); the camera's pitch left out would put z 1 m off.
    np.testing.assert_allclose(p, [3.0, 0.3, 1.05], atol=0.03)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["camera"] == "fixed, pitch -20 deg"
