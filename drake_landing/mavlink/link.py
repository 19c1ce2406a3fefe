"""A MAVLink 2 link to an autopilot: HEARTBEAT at 1 Hz as an onboard controller, one
``LANDING_TARGET`` per estimate, the vehicle's ``ATTITUDE`` and ``LOCAL_POSITION_NED`` read
back. pymavlink encodes and parses (its MAVLink 2 ``common`` dialect, whatever pymavlink's
global dialect is) and opens the connection strings it knows (``udpout:HOST:PORT``,
``udpin:HOST:PORT``, ``tcp:HOST:PORT``, ``/dev/ttyUSB0,921600``).

A link that fails never stops the caller: the bytes are written here, not by pymavlink's
``write`` (which drops errors without saying), so that every failed message is counted
(``errors``), the first one warned about once, and a lost TCP peer or serial port reopened
in the background each second. A bad connection string raises :class:`LinkError`.
"""
from __future__ import annotations

import math
import os
import re
import sys
import threading
import time
from dataclasses import dataclass

from drake_landing.mavlink.target import MAV_FRAME, Attitude, LandingTarget

SCHEMES = ("udpout", "udpin", "udp", "tcp")  # udp: is udpin, as in pymavlink
HEARTBEAT_PERIOD_S = 1.0
POLL_PERIOD_S = 0.02  # the background thread's read and reconnect cadence
RECONNECT_PERIOD_S = 1.0
MAV_COMP_ID_ONBOARD_COMPUTER = 191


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

    def as_dict(self) -> dict:
        return {"landing_targets": self.landing_targets,
                "landing_targets_failed": self.landing_targets_failed,
                "heartbeats": self.heartbeats,
                "errors": self.errors, "received": self.received,
                "reconnects": self.reconnects, "first_error": self.first_error}


class MavlinkLink:
    """A MAVLink 2 link from this computer (system system_id, component 191, the onboard
    computer) to an autopilot. ``send_landing_target`` from the estimating thread; a daemon
    thread sends the heartbeat, reads what comes back and reopens a lost link."""

    def __init__(self, url: str, system_id: int = 1, warn=None):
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
        self._attitude: tuple[float, float, float] | None = None
        self._p_N: tuple[float, float, float] | None = None
        self._stop = threading.Event()
        self._next_open = 0.0
        self._open()
        self._thread = threading.Thread(target=self._run, name="mavlink", daemon=True)
        self._thread.start()

    # -- what the caller sees ----------------------------------------------------------------
    def attitude(self) -> Attitude | None:
        """The vehicle's latest ATTITUDE (and LOCAL_POSITION_NED), None before one comes."""
        with self._lock:
            if self._attitude is None:
                return None
            return Attitude(*self._attitude, p_N=self._p_N)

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
        m = self._mavlink
        next_beat = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            if self._conn is None and now >= self._next_open:
                self._open()
            if now >= next_beat:
                next_beat += HEARTBEAT_PERIOD_S * max(1, math.ceil((now - next_beat)
                                                                  / HEARTBEAT_PERIOD_S))
                beat = self._mav.heartbeat_encode(
                    m.MAV_TYPE_ONBOARD_CONTROLLER, m.MAV_AUTOPILOT_INVALID, 0, 0,
                    m.MAV_STATE_ACTIVE)
                if self._send(beat):
                    self.stats.heartbeats += 1
            self._receive()
            self._stop.wait(POLL_PERIOD_S)

    def _receive(self) -> None:
        conn = self._conn
        if conn is None:
            return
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
            return
        except Exception as e:
            with self._lock:
                self._failed(e)
            return
        try:
            messages = self._mav.parse_buffer(data) or []
        except self._mavlink.MAVError:
            return
        for msg in messages:
            self._read(msg)

    def _read(self, msg) -> None:
        self.stats.received += 1
        kind = msg.get_type()
        with self._lock:
            if kind == "ATTITUDE":
                self._attitude = (msg.roll, msg.pitch, msg.yaw)
            elif kind == "LOCAL_POSITION_NED":
                self._p_N = (msg.x, msg.y, msg.z)

