"""The vehicle's telemetry as the estimate uses it: each value read from the link checked,
kept in a short history keyed on the autopilot's clock (``time_boot_ms``), that clock mapped
to this computer's, and the vehicle's attitude and position matched to a frame's capture
time (pure Python: no link, no pymavlink).

The clock map prefers round trips (a ``TIMESYNC`` request of this computer answered by the
autopilot: the offset at the middle of the shortest recent round trip) and otherwise takes
one-way samples (each stamped message: its stamp is at most its arrival, so the largest
stamp-minus-arrival of the last few seconds is the one least delayed). A message whose
stamp is in this computer's future, or more than CLOCK_JUMP_S in its past, does not fit the
map: it is refused, unless CLOCK_JUMP_CONFIRM such messages in a row agree, when the
autopilot has restarted (or its clock jumped) and the map and history start again.
"""
from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import dataclass, field

DEFAULT_MAX_AGE_S = 0.1  # docs/real_vehicle.md: vehicle data older than this is stale
HISTORY_S = 2.0  # samples kept behind the newest
CLOCK_WINDOW_S = 10.0  # the one-way samples the clock map looks back on
CLOCK_JUMP_S = 0.5  # a stamp this far from the map is not the same clock
CLOCK_JUMP_CONFIRM = 3  # messages in a row that agree on a new clock
ARRIVAL_TOLERANCE_S = 0.02  # a stamp may map this far after its arrival (the map's error)
MAX_RATE_RAD_S = 35.0  # a 2000 deg/s gyro's range
MAX_POSITION_M = 1e5
MAX_SPEED_M_S = 200.0


@dataclass(frozen=True)
class AttitudeSample:
    """ATTITUDE: the autopilot's time (s since its boot), roll, pitch, yaw (rad, yaw wrapped
    to -pi..pi) and the body rates p, q, r (rad/s)."""
    t_boot_s: float
    roll: float
    pitch: float
    yaw: float
    rates: tuple[float, float, float]


@dataclass(frozen=True)
class PositionSample:
    """LOCAL_POSITION_NED: the autopilot's time (s), position and velocity in NED (m, m/s)."""
    t_boot_s: float
    p_N: tuple[float, float, float]
    v_N: tuple[float, float, float]


@dataclass(frozen=True)
class VehicleState:
    """The vehicle at one instant: attitude (rad), its local position (m, None without
    LOCAL_POSITION_NED) and how far that instant is from the samples it came from (s)."""
    roll: float
    pitch: float
    yaw: float
    p_N: tuple[float, float, float] | None
    attitude_age_s: float
    position_age_s: float | None


def wrap_pi(angle: float) -> float:
    return math.remainder(angle, 2 * math.pi)


def attitude_problem(time_boot_ms, roll, pitch, yaw, rates) -> str:
    """Why ATTITUDE's fields are not a vehicle's ("" if they are)."""
    values = (time_boot_ms, roll, pitch, yaw, *rates)
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
        return "non_finite"
    if time_boot_ms < 0 or abs(roll) > math.pi + 1e-3 or abs(pitch) > math.pi / 2 + 1e-3 \
            or abs(yaw) > 2 * math.pi + 1e-3 or max(abs(r) for r in rates) > MAX_RATE_RAD_S:
        return "out_of_range"
    return ""


def position_problem(time_boot_ms, p_N, v_N) -> str:
    """Why LOCAL_POSITION_NED's fields are not a vehicle's ("" if they are)."""
    values = (time_boot_ms, *p_N, *v_N)
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
        return "non_finite"
    if time_boot_ms < 0 or max(abs(v) for v in p_N) > MAX_POSITION_M \
            or math.sqrt(sum(v * v for v in v_N)) > MAX_SPEED_M_S:
        return "out_of_range"
    return ""


class ClockMap:
    """The autopilot's clock (s since its boot) to this computer's monotonic clock (s):
    local = boot + offset."""

    def __init__(self):
        self._one_way: deque[tuple[float, float]] = deque()  # (arrival, arrival - stamp)
        self._round_trips: deque[tuple[float, float, float]] = deque()  # (at, rtt, offset)

    @property
    def offset_s(self) -> float | None:
        if self._round_trips:
            return min(self._round_trips, key=lambda r: r[1])[2]
        if self._one_way:
            return min(d for _, d in self._one_way)
        return None

    @property
    def source(self) -> str:
        return "timesync" if self._round_trips else ("one_way" if self._one_way else "none")

    def fits(self, t_boot_s: float, t_arrival_s: float) -> bool:
        """Whether a message stamped t_boot_s that arrived at t_arrival_s is of this clock
        (not from this computer's future, nor CLOCK_JUMP_S late)."""
        offset = self.offset_s
        if offset is None:
            return True
        delay = t_arrival_s - (t_boot_s + offset)
        return -ARRIVAL_TOLERANCE_S - (0 if self._round_trips else CLOCK_JUMP_S) <= delay \
            <= CLOCK_JUMP_S

    def observe_one_way(self, t_boot_s: float, t_arrival_s: float) -> None:
        self._one_way.append((t_arrival_s, t_arrival_s - t_boot_s))
        while self._one_way and self._one_way[0][0] < t_arrival_s - CLOCK_WINDOW_S:
            self._one_way.popleft()

    def observe_round_trip(self, t_sent_s: float, t_boot_s: float, t_back_s: float) -> None:
        """A TIMESYNC answer: sent at t_sent_s, stamped t_boot_s by the autopilot, back at
        t_back_s (this computer's monotonic clock)."""
        rtt = t_back_s - t_sent_s
        if not 0 <= rtt < 1.0:
            return
        self._round_trips.append((t_back_s, rtt, 0.5 * (t_sent_s + t_back_s) - t_boot_s))
        while self._round_trips and self._round_trips[0][0] < t_back_s - CLOCK_WINDOW_S:
            self._round_trips.popleft()

    def to_boot(self, t_local_s: float) -> float | None:
        offset = self.offset_s
        return None if offset is None else t_local_s - offset


@dataclass
class TelemetryStats:
    """Counts of what the telemetry did with the messages it was given."""
    attitude: int = 0
    position: int = 0
    refused: dict = field(default_factory=dict)  # reason -> count
    clock_resets: int = 0

    def refuse(self, reason: str) -> None:
        self.refused[reason] = self.refused.get(reason, 0) + 1

    def as_dict(self) -> dict:
        return {"attitude": self.attitude, "position": self.position,
                "refused": dict(self.refused), "clock_resets": self.clock_resets}


class Telemetry:
    """The checked history of the vehicle's ATTITUDE and LOCAL_POSITION_NED."""

    def __init__(self):
        self.clock = ClockMap()
        self.stats = TelemetryStats()
        self._attitude: list[AttitudeSample] = []
        self._position: list[PositionSample] = []
        self._misfits: list[float] = []  # arrival - stamp of the last refused-as-misfit

    # -- messages in -------------------------------------------------------------------------
    def add_attitude(self, time_boot_ms, roll, pitch, yaw, rates, t_arrival_s: float) -> bool:
        """One ATTITUDE, received at t_arrival_s (monotonic); False if refused (counted)."""
        problem = attitude_problem(time_boot_ms, roll, pitch, yaw, rates)
        if problem:
            self.stats.refuse(problem)
            return False
        sample = AttitudeSample(time_boot_ms / 1000.0, float(roll), float(pitch),
                                wrap_pi(float(yaw)), tuple(float(r) for r in rates))
        if not self._stamped(sample.t_boot_s, t_arrival_s, self._attitude, sample):
            return False
        self.stats.attitude += 1
        return True

    def add_position(self, time_boot_ms, p_N, v_N, t_arrival_s: float) -> bool:
        """One LOCAL_POSITION_NED; False if refused (counted)."""
        problem = position_problem(time_boot_ms, p_N, v_N)
        if problem:
            self.stats.refuse(problem)
            return False
        sample = PositionSample(time_boot_ms / 1000.0, tuple(float(v) for v in p_N),
                                tuple(float(v) for v in v_N))
        if not self._stamped(sample.t_boot_s, t_arrival_s, self._position, sample):
            return False
        self.stats.position += 1
        return True

    def add_clock_sample(self, t_boot_s: float, t_arrival_s: float) -> None:
        """A stamp of the autopilot's clock with no vehicle data (a TIMESYNC request)."""
        if math.isfinite(t_boot_s) and t_boot_s >= 0 and self.clock.fits(t_boot_s, t_arrival_s):
            self.clock.observe_one_way(t_boot_s, t_arrival_s)

    def _stamped(self, t_boot_s: float, t_arrival_s: float, history: list, sample) -> bool:
        if not self.clock.fits(t_boot_s, t_arrival_s):
            delay = t_arrival_s - t_boot_s
            if self._misfits and abs(delay - self._misfits[-1]) > 0.05:
                self._misfits.clear()
            self._misfits.append(delay)
            if len(self._misfits) < CLOCK_JUMP_CONFIRM:
                self.stats.refuse("clock_mismatch")
                return False
            self._restart()  # the autopilot rebooted, or its clock jumped
        self._misfits.clear()
        self.clock.observe_one_way(t_boot_s, t_arrival_s)
        times = [s.t_boot_s for s in history]
        i = bisect.bisect_left(times, t_boot_s)
        if i < len(times) and times[i] == t_boot_s:
            self.stats.refuse("duplicate")
            return False
        if times and t_boot_s < times[-1] - HISTORY_S:
            self.stats.refuse("out_of_order")
            return False
        history.insert(i, sample)  # a datagram that overtook another goes in its place
        while history and history[0].t_boot_s < history[-1].t_boot_s - HISTORY_S:
            history.pop(0)
        return True

    def _restart(self) -> None:
        self.stats.clock_resets += 1
        self.clock = ClockMap()
        self._attitude.clear()
        self._position.clear()

    # -- the vehicle at a frame's capture ------------------------------------------------------
    def vehicle_at(self, t_local_s: float) -> VehicleState | None:
        """The vehicle at t_local_s (this computer's monotonic clock): between the samples
        around it interpolated, beyond the newest (or before the oldest) carried on by the
        rates and the velocity; None before any ATTITUDE."""
        t = self.clock.to_boot(t_local_s)
        if t is None or not self._attitude:
            return None
        roll, pitch, yaw, attitude_age = _attitude_at(self._attitude, t)
        p_N, position_age = (None, None) if not self._position else _position_at(
            self._position, t)
        return VehicleState(roll, pitch, yaw, p_N, attitude_age, position_age)


def _neighbours(history: list, t: float):
    times = [s.t_boot_s for s in history]
    i = bisect.bisect_left(times, t)
    before = history[i - 1] if i > 0 else None
    after = history[i] if i < len(history) else None
    return before, after


def _attitude_at(history: list[AttitudeSample], t: float):
    before, after = _neighbours(history, t)
    if before is not None and after is not None:
        w = (t - before.t_boot_s) / (after.t_boot_s - before.t_boot_s)
        yaw = before.yaw + w * wrap_pi(after.yaw - before.yaw)
        return (before.roll + w * (after.roll - before.roll),
                before.pitch + w * (after.pitch - before.pitch), wrap_pi(yaw),
                min(t - before.t_boot_s, after.t_boot_s - t))
    s = before if before is not None else after
    dt = t - s.t_boot_s
    # Body rates to Euler-angle rates (ZYX), the sample's own.
    p, q, r = s.rates
    sr, cr = math.sin(s.roll), math.cos(s.roll)
    cp = max(math.cos(s.pitch), 1e-3)
    roll_rate = p + math.tan(s.pitch) * (q * sr + r * cr)
    pitch_rate = q * cr - r * sr
    yaw_rate = (q * sr + r * cr) / cp
    return (s.roll + roll_rate * dt, s.pitch + pitch_rate * dt,
            wrap_pi(s.yaw + yaw_rate * dt), abs(dt))


def _position_at(history: list[PositionSample], t: float):
    before, after = _neighbours(history, t)
    if before is not None and after is not None:
        w = (t - before.t_boot_s) / (after.t_boot_s - before.t_boot_s)
        p = tuple(a + w * (b - a) for a, b in zip(before.p_N, after.p_N))
        return p, min(t - before.t_boot_s, after.t_boot_s - t)
    s = before if before is not None else after
    dt = t - s.t_boot_s
    return tuple(p + v * dt for p, v in zip(s.p_N, s.v_N)), abs(dt)
