"""A MAVLink 2 link to an autopilot: HEARTBEAT at 1 Hz as an onboard controller, one
``LANDING_TARGET`` per estimate, the vehicle's ``ATTITUDE`` and ``LOCAL_POSITION_NED`` read
back, ``TIMESYNC`` answered and asked. pymavlink encodes and parses (its MAVLink 2
``common`` dialect, whatever pymavlink's global dialect is) and opens the connection strings
it knows (``udpout:HOST:PORT``, ``udpin:HOST:PORT``, ``tcp:HOST:PORT``,
``/dev/ttyUSB0,921600``).

A link that fails never stops the caller: the bytes are written here, not by pymavlink's
``write`` (which drops errors without saying), so that every failed message is counted
(``errors``), the first one warned about once, and a lost TCP peer or serial port reopened
in the background each second. A bad connection string raises :class:`LinkError`.

What comes back never reaches the caller unchecked: the telemetry's values are checked and
kept by the autopilot's clock (:mod:`~drake_landing.mavlink.telemetry`), the caller asks for
the vehicle at a frame's capture time (:meth:`MavlinkLink.vehicle_at`), and whatever the link
receives (garbage, broken or non-finite messages) is counted, never raised. The autopilot's
``TIMESYNC`` requests are answered with this computer's Unix time (the clock of
``LANDING_TARGET.time_usec``), so that PX4 maps the targets' stamps onto its own clock; this
link's own requests (its monotonic clock) map the autopilot's ``time_boot_ms``. Once an
autopilot's heartbeat is heard, the streams the caller needs are asked for with
``MAV_CMD_SET_MESSAGE_INTERVAL`` (again every few seconds while they come slower).
"""
from __future__ import annotations

import math
import os
import re
import select
import sys
import threading
import time
from dataclasses import dataclass

from drake_landing.mavlink.target import MAV_FRAME, Attitude, LandingTarget
from drake_landing.mavlink.telemetry import Telemetry, VehicleState

SCHEMES = ("udpout", "udpin", "udp", "tcp")  # udp: is udpin, as in pymavlink
HEARTBEAT_PERIOD_S = 1.0
POLL_PERIOD_S = 0.02  # the background thread's longest wait for bytes (and reconnects)
MAX_READS_PER_POLL = 256
RECONNECT_PERIOD_S = 1.0
MAV_COMP_ID_ONBOARD_COMPUTER = 191
MAV_AUTOPILOT_INVALID = 8
TIMESYNC_PERIOD_S = 1.0
STREAM_REQUEST_PERIOD_S = 5.0
# The streams asked for (message id: Hz): PX4's onboard link's own rates for them.
ATTITUDE_ID, LOCAL_POSITION_NED_ID = 30, 32
STREAM_RATES_HZ = {ATTITUDE_ID: 50.0, LOCAL_POSITION_NED_ID: 30.0}


class LinkError(ValueError):
    """A connection string that names no link: one line for the user."""


def check_url(url: str) -> tuple[str, str]:
    """(scheme, address) of a pymavlink connection string, or LinkError. Serial devices:
    ``DEVICE[,BAUD]`` ('serial', the device), the device present when the link opens."""
    m = re.fullmatch(r"([a-z]+):(.*)", url)
    if m and m.group(1) in SCHEMES:
        scheme, address = m.groups()
        host, sep, port = address.rpartition(":")
        if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
            raise LinkError(f"--mavlink {url}: {scheme} needs HOST:PORT with a port 1-65535")
        return scheme, address
    if m and not url.startswith(("/", "COM")):
        raise LinkError(f"--mavlink {url}: unknown link (use udpout:HOST:PORT, "
                        "udpin:HOST:PORT, tcp:HOST:PORT or DEVICE,BAUD)")
    device, _, baud = url.partition(",")
    if baud and not (baud.isdigit() and int(baud) > 0):
        raise LinkError(f"--mavlink {url}: the baud rate must be a positive integer")
    if not os.path.exists(device):
        raise LinkError(f"--mavlink {url}: no serial device {device}")
    return "serial", url


@dataclass
class LinkStats:
    """What the link did: messages sent, failed (not sent: no peer, an error, a full
    buffer), heartbeats, messages received, and the first failure's reason."""
    landing_targets: int = 0
    landing_targets_failed: int = 0
    heartbeats: int = 0
    errors: int = 0
    received: int = 0
    reconnects: int = 0
    first_error: str = ""
    unreadable: int = 0  # bytes or messages that did not parse, or could not be read
    timesync_answered: int = 0
    stream_requests: int = 0

    def as_dict(self) -> dict:
        return {"landing_targets": self.landing_targets,
                "landing_targets_failed": self.landing_targets_failed,
                "heartbeats": self.heartbeats,
                "errors": self.errors, "received": self.received,
                "reconnects": self.reconnects, "first_error": self.first_error,
                "unreadable": self.unreadable, "timesync_answered": self.timesync_answered,
                "stream_requests": self.stream_requests}


class MavlinkLink:
    """A MAVLink 2 link from this computer (system system_id, component 191, the onboard
    computer) to an autopilot. ``send_landing_target`` from the estimating thread; a daemon
    thread sends the heartbeat, reads what comes back and reopens a lost link."""

    def __init__(self, url: str, system_id: int = 1, warn=None,
                 streams: tuple[int, ...] = ()):
        self.url = url
        self.scheme, self.address = check_url(url)
        from pymavlink.dialects.v20 import common  # noqa: PLC0415 (the optional extra)
        self._mavlink = common
        self._mav = common.MAVLink(self, srcSystem=system_id,
                                   srcComponent=MAV_COMP_ID_ONBOARD_COMPUTER)
        self._mav.robust_parsing = True
        self.stats = LinkStats()
        self._warn = warn or (lambda text: print(text, file=sys.stderr))
        self._lock = threading.Lock()
        self._conn = None
        self._pending = b""  # the unsent tail of a TCP write (a message is never split)
        self.telemetry = Telemetry()
        self._streams = tuple(streams)  # message ids to ask the autopilot for
        self._received_ids: dict[int, list[float]] = {}  # id -> arrival times, last 5 s
        self._autopilot: tuple[int, int] | None = None  # (system, component) heard
        self._timesync_sent: dict[int, float] = {}  # our request's ts1 (ns) -> sent at
        self._stop = threading.Event()
        self._next_open = 0.0
        self._open()
        self._thread = threading.Thread(target=self._run, name="mavlink", daemon=True)
        self._thread.start()

    # -- what the caller sees ----------------------------------------------------------------
    def vehicle_at(self, t_monotonic_s: float) -> VehicleState | None:
        """The vehicle at t_monotonic_s (time.monotonic()): its checked ATTITUDE and
        LOCAL_POSITION_NED matched to that instant by the autopilot's clock, with their
        ages (:meth:`Telemetry.vehicle_at`); None before the first ATTITUDE."""
        with self._lock:
            return self.telemetry.vehicle_at(t_monotonic_s)

    def attitude(self) -> Attitude | None:
        """The vehicle now (:meth:`vehicle_at` this instant), None before an ATTITUDE."""
        state = self.vehicle_at(time.monotonic())
        if state is None:
            return None
        return Attitude(state.roll, state.pitch, state.yaw, p_N=state.p_N)

    def send_landing_target(self, time_usec: int, target: LandingTarget | None,
                            position_valid: bool) -> bool:
        """One LANDING_TARGET (VISION_FIDUCIAL): the pad's position with position_valid,
        else the angles and distance only (target None: no angles, zeros). False if not
        sent (counted)."""
        m = self._mavlink
        if target is None:
            frame, xyz, q, angles = "body_frd", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), (0, 0, 0)
        else:
            frame, xyz, q = target.frame, tuple(target.p), tuple(target.q)
            angles = (target.angle_x, target.angle_y, target.distance)
        if not position_valid:
            xyz, q = (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)
        msg = self._mav.landing_target_encode(
            time_usec=int(time_usec), target_num=0, frame=MAV_FRAME[frame],
            angle_x=angles[0], angle_y=angles[1], distance=angles[2], size_x=0.0,
            size_y=0.0, x=xyz[0], y=xyz[1], z=xyz[2], q=q,
            type=m.LANDING_TARGET_TYPE_VISION_FIDUCIAL, position_valid=int(position_valid))
        ok = self._send(msg)
        if ok:
            self.stats.landing_targets += 1
        else:
            self.stats.landing_targets_failed += 1
        return ok

    def close(self) -> None:
        """Stops the thread and closes the link, a TCP message's unsent tail sent first
        (half a second at most; else that message is counted failed)."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        with self._lock:
            if self._pending and self._conn is not None:
                try:
                    self._conn.port.settimeout(0.5)
                    self._conn.port.sendall(self._pending)
                except OSError:
                    self.stats.landing_targets -= 1
                    self.stats.landing_targets_failed += 1
                self._pending = b""
            self._close_conn()

    # -- writing -----------------------------------------------------------------------------
    def write(self, buf: bytes) -> None:
        """pymavlink's MAVLink object writes here (under self._lock): raises OSError when
        the bytes cannot go."""
        conn = self._conn
        if conn is None:
            raise OSError("not connected")
        if self.scheme == "serial":
            conn.port.write(buf)
        elif self.scheme == "tcp":
            self._write_stream(conn, buf)
        elif getattr(conn, "udp_server", False):  # udpin: answer whoever last wrote
            if conn.last_address is None:
                raise OSError("no peer has written to this udpin link yet")
            conn.port.sendto(buf, conn.last_address)
        else:
            conn.port.sendto(buf, conn.destination_addr)

    def _write_stream(self, conn, buf: bytes) -> None:
        if conn.port is None:
            raise OSError("no TCP peer")
        if self._pending:
            self._pending = self._pending[conn.port.send(self._pending):]
            if self._pending:
                raise BlockingIOError("the socket's buffer is full")
        sent = conn.port.send(buf)
        self._pending = buf[sent:]

    def _send(self, msg) -> bool:
        with self._lock:
            try:
                self._mav.send(msg)
                return True
            except Exception as e:  # OSError, serial.SerialException, a peer gone
                self._failed(e)
                return False

    def _failed(self, error: Exception) -> None:
        self.stats.errors += 1
        if not self.stats.first_error:
            self.stats.first_error = f"{type(error).__name__}: {error}"
            self._warn(f"warning: MAVLink link {self.url}: {self.stats.first_error} "
                       "(estimation goes on; failed messages are counted in the summary)")
        if not isinstance(error, BlockingIOError) and self.scheme in ("tcp", "serial"):
            self._close_conn()  # reopened by the background thread

    # -- the connection ----------------------------------------------------------------------
    def _open(self) -> None:
        from pymavlink import mavutil  # noqa: PLC0415
        self._next_open = time.monotonic() + RECONNECT_PERIOD_S
        try:
            if self.scheme == "serial":
                device, _, baud = self.url.partition(",")
                conn = mavutil.mavlink_connection(device, baud=int(baud or 115200),
                                                  autoreconnect=False)
                if getattr(conn, "port", None) is None or not conn.port.is_open:
                    raise OSError(f"cannot open {device}")
            else:
                conn = mavutil.mavlink_connection(self.url, retries=0, autoreconnect=False)
        except Exception as e:
            with self._lock:
                self._failed(e)
            return
        with self._lock:
            if self._conn is not None:
                self.stats.reconnects += 1
            self._conn, self._pending = conn, b""

    def _close_conn(self) -> None:
        conn, self._conn = self._conn, None
        if conn is not None:
            try:
                conn.close()
            except Exception:  # already gone
                pass

    def _run(self) -> None:
        next_beat = next_sync = time.monotonic()
        next_request = 0.0
        while not self._stop.is_set():
            now = time.monotonic()
            try:
                if self._conn is None and now >= self._next_open:
                    self._open()
                if now >= next_beat:
                    next_beat += HEARTBEAT_PERIOD_S * max(1, math.ceil((now - next_beat)
                                                                      / HEARTBEAT_PERIOD_S))
                    self._send_heartbeat()
                if now >= next_sync:
                    next_sync = now + TIMESYNC_PERIOD_S
                    self._send_timesync_request(now)
                if self._autopilot is not None and now >= next_request:
                    next_request = now + STREAM_REQUEST_PERIOD_S
                    self._request_streams(now)
                for _ in range(MAX_READS_PER_POLL):  # all that is waiting
                    if not self._receive():
                        break
            except Exception as e:  # nothing the link does stops it
                with self._lock:
                    self.stats.unreadable += 1
                    self._failed(e)
            self._wait_readable(POLL_PERIOD_S)

    def _wait_readable(self, timeout_s: float) -> None:
        """Until the link has bytes to read (their arrival time is then the reading's), a
        stop, or timeout_s."""
        conn = self._conn
        try:
            fd = conn.port.fileno()
            select.select([fd], [], [], timeout_s)
        except Exception:  # no link, or a port select() cannot watch
            self._stop.wait(timeout_s)

    def _send_heartbeat(self) -> None:
        m = self._mavlink
        beat = self._mav.heartbeat_encode(m.MAV_TYPE_ONBOARD_CONTROLLER, m.MAV_AUTOPILOT_INVALID,
                                          0, 0, m.MAV_STATE_ACTIVE)
        if self._send(beat):
            self.stats.heartbeats += 1

    def _send_timesync_request(self, now: float) -> None:
        ts1 = time.monotonic_ns()
        self._timesync_sent = {k: v for k, v in self._timesync_sent.items() if v > now - 10}
        self._timesync_sent[ts1] = now
        self._send(self._mav.timesync_encode(0, ts1))

    def _request_streams(self, now: float) -> None:
        """MAV_CMD_SET_MESSAGE_INTERVAL for each wanted stream arriving at under half its
        rate over the last STREAM_REQUEST_PERIOD_S."""
        system, component = self._autopilot
        for msg_id in self._streams:
            rate = STREAM_RATES_HZ.get(msg_id, 10.0)
            recent = [t for t in self._received_ids.get(msg_id, []) if t > now - 5.0]
            if len(recent) >= 0.5 * rate * STREAM_REQUEST_PERIOD_S:
                continue
            command = self._mav.command_long_encode(
                system, component, self._mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                float(msg_id), 1e6 / rate, 0, 0, 0, 0, 0)
            if self._send(command):
                self.stats.stream_requests += 1

    def _receive(self) -> bool:
        """Reads and handles what one read gives; False when nothing was waiting."""
        conn = self._conn
        if conn is None:
            return False
        try:
            if self.scheme == "serial":
                data = conn.port.read(conn.port.in_waiting or 0)
            elif getattr(conn, "udp_server", False):
                data, conn.last_address = conn.port.recvfrom(65535)
            else:
                data = conn.port.recv(65535)
                if not data and self.scheme == "tcp":
                    raise ConnectionResetError("the TCP peer closed the link")
        except (BlockingIOError, InterruptedError):
            return False
        except Exception as e:
            with self._lock:
                self._failed(e)
            return False
        if not data:
            return False
        arrived = time.monotonic()
        try:
            messages = self._mav.parse_buffer(data) or []
        except Exception:  # pymavlink's MAVError, or a struct error on a broken packet
            self.stats.unreadable += 1
            return True
        for msg in messages:
            try:
                self._read(msg, arrived)
            except Exception:  # a message whose fields do not decode as they should
                self.stats.unreadable += 1
        return True

    def _read(self, msg, arrived: float) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            self.stats.unreadable += 1
            return
        self.stats.received += 1
        msg_id = msg.get_msgId()
        times = self._received_ids.setdefault(msg_id, [])
        times.append(arrived)
        if len(times) > 512:
            del times[:256]
        with self._lock:
            if kind == "ATTITUDE":
                self.telemetry.add_attitude(msg.time_boot_ms, msg.roll, msg.pitch, msg.yaw,
                                            (msg.rollspeed, msg.pitchspeed, msg.yawspeed),
                                            arrived)
            elif kind == "LOCAL_POSITION_NED":
                self.telemetry.add_position(msg.time_boot_ms, (msg.x, msg.y, msg.z),
                                            (msg.vx, msg.vy, msg.vz), arrived)
            elif kind == "TIMESYNC":
                self._timesync(msg, arrived)
            elif kind == "HEARTBEAT" and msg.autopilot != MAV_AUTOPILOT_INVALID \
                    and self._autopilot is None:
                self._autopilot = (msg.get_srcSystem(), msg.get_srcComponent())

    def _timesync(self, msg, arrived: float) -> None:
        """A request (tc1 0) answered with this computer's Unix time in ns; an answer to
        one of this link's requests (its ts1) maps the autopilot's clock."""
        if msg.tc1 == 0:
            self.telemetry.add_clock_sample(msg.ts1 / 1e9, arrived)
            reply = self._mav.timesync_encode(time.time_ns(), msg.ts1)
            try:
                self._mav.send(reply)
                self.stats.timesync_answered += 1
            except Exception as e:
                self._failed(e)
            return
        sent = self._timesync_sent.pop(msg.ts1, None)
        if sent is not None and msg.tc1 > 0:
            self.telemetry.clock.observe_round_trip(sent, msg.tc1 / 1e9, arrived)
