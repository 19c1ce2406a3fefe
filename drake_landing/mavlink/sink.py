"""``LandingTargetSink``: each pose of the estimate command (``python -m drake_landing.estimate
... --mavlink URL``) turned into the pad's position relative to the vehicle, written to
poses.csv and, with a link, sent as a ``LANDING_TARGET``.

Where the target's frame needs the vehicle's attitude (a level camera's vector in the body
frame, a fixed camera's in the level frame) or its position (``local_ned``), the link's
telemetry at the frame's capture time is used, and only when it is within ``max_age_s`` of
that instant; otherwise the target goes out with ``position_valid = 0`` and the angles
only, and is counted (``stale_vehicle_data``). Without a link (``--pad-offset`` alone) the
vehicle is taken as level."""
from __future__ import annotations

import math

import numpy as np

from drake_landing.cue_pose.layout import CuePoseVector
from drake_landing.field.live import CapturedFrame
from drake_landing.mavlink.link import (
    ATTITUDE_ID,
    LOCAL_POSITION_NED_ID,
    MavlinkLink,
)
from drake_landing.mavlink.target import Attitude, Mounting, landing_target
from drake_landing.mavlink.telemetry import DEFAULT_MAX_AGE_S, VehicleState

COLUMNS = ("target_x", "target_y", "target_z", "target_distance", "mavlink_sent",
           "position_valid", "vehicle_age_ms")


def vehicle_data_needed(frame: str, mounting: Mounting) -> tuple[bool, bool]:
    """(attitude, position): what the vehicle must tell for a target in frame."""
    if frame == "local_ned":
        return True, True
    return (frame == "body_frd") == mounting.level, False


def streams_needed(frame: str, mounting: Mounting) -> tuple[int, ...]:
    """The MAVLink message ids the link should ask the autopilot for."""
    attitude, position = vehicle_data_needed(frame, mounting)
    return (ATTITUDE_ID,) * attitude + (LOCAL_POSITION_NED_ID,) * position


class LandingTargetSink:
    """The pad relative to the vehicle in frame (body_frd, local_frd, local_ned) for every
    accepted pose; link (None: poses.csv only) gets a LANDING_TARGET per frame:
    position_valid 1 with the position, else 0 with the angles (a pose but no fresh
    vehicle data) or nothing (no pose)."""
    columns = COLUMNS

    def __init__(self, mounting: Mounting, frame: str = "body_frd",
                 link: MavlinkLink | None = None, max_age_s: float = DEFAULT_MAX_AGE_S):
        if not (math.isfinite(max_age_s) and max_age_s > 0):
            raise ValueError(f"the vehicle data's age limit must be > 0 s (got {max_age_s:g})")
        self.mounting, self.frame, self.link = mounting, frame, link
        self.max_age_s = max_age_s
        self.needs = vehicle_data_needed(frame, mounting)
        self.no_attitude = 0  # poses with no vehicle data at all
        self.stale = 0  # poses whose vehicle data were older than max_age_s
        self.valid_targets = 0
        self._closed = False

    def send(self, frame: CapturedFrame, pose: np.ndarray | None,
             attitude: np.ndarray | None, vehicle_time_s: float | None = None) -> list:
        """The frame's LANDING_TARGET and poses.csv cells; vehicle_time_s: the frame's
        capture on time.monotonic()'s clock (default: its capture_s)."""
        target, valid, age_ms = None, False, ""
        if pose is not None:
            vehicle, age = self._vehicle(frame.capture_s if vehicle_time_s is None
                                         else vehicle_time_s)
            if age is not None:
                age_ms = f"{1000.0 * age:.1f}"
            args = (*CuePoseVector(pose).pose, attitude[0], attitude[1], self.mounting)
            fresh = vehicle is not None and (not any(self.needs) or age <= self.max_age_s)
            if any(self.needs) and self.link is not None and not fresh:
                self.stale += vehicle is not None
                self.no_attitude += vehicle is None
                # Angles only: the line of sight in the body frame as the last data say.
                target = _finite(landing_target(*args, "body_frd", vehicle))
            else:
                target = _finite(landing_target(*args, self.frame, vehicle))
                valid = target is not None
        sent = ""
        if self.link is not None:
            sent = int(self.link.send_landing_target(frame.capture_unix_us, target, valid))
        self.valid_targets += valid
        if not valid:
            return ["", "", "", "", sent, 0 if pose is not None else "", age_ms]
        return [f"{v:.17g}" for v in (*target.p, target.distance)] + [sent, 1, age_ms]

    def _vehicle(self, t_s: float) -> tuple[Attitude | None, float | None]:
        """The vehicle's attitude (and position) at t_s and the age of the part the frame
        needs (None without a link: level, at the origin)."""
        if self.link is None:
            return Attitude(), None
        state: VehicleState | None = self.link.vehicle_at(t_s)
        if state is None:
            return None, None
        need_attitude, need_position = self.needs
        if need_position and state.p_N is None:
            return None, None
        ages = [state.attitude_age_s if need_attitude else 0.0,
                state.position_age_s if need_position else 0.0]
        return Attitude(state.roll, state.pitch, state.yaw, p_N=state.p_N), max(ages)

    def summary(self) -> dict:
        out = {"target_frame": self.frame, "pad_offset_m": list(self.mounting.pad_offset_m),
               "camera": "level" if self.mounting.level
               else f"fixed, pitch {self.mounting.pitch_deg:g} deg"}
        if self.link is not None:
            out["mavlink"] = {"url": self.link.url, **self.link.stats.as_dict(),
                              "no_attitude": self.no_attitude,
                              "stale_vehicle_data": self.stale,
                              "position_valid": self.valid_targets,
                              "max_vehicle_age_ms": 1000.0 * self.max_age_s,
                              "telemetry": self.link.telemetry.stats.as_dict(),
                              "clock": self.link.telemetry.clock.source}
        return out

    def close(self) -> None:
        """Closes the link (once: the run closes it before its summary, the caller after)."""
        if self.link is not None and not self._closed:
            self._closed = True
            self.link.close()


def _finite(target):
    """The target, or None if any of its numbers is not finite."""
    if target is None:
        return None
    values = (*target.p, *target.q, target.distance, target.angle_x, target.angle_y)
    return target if all(math.isfinite(float(v)) for v in values) else None
