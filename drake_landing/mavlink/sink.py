"""``LandingTargetSink``: each pose of the estimate command (``python -m drake_landing.estimate
... --mavlink URL``) turned into the pad's position relative to the vehicle, written to
poses.csv and, with a link, sent as a ``LANDING_TARGET``."""
from __future__ import annotations

import numpy as np

from drake_landing.mavlink.link import MavlinkLink
from drake_landing.mavlink.target import Mounting, landing_target
from drake_landing.perception.cue_pose import I
from drake_landing.perception.live import CapturedFrame

COLUMNS = ("target_x", "target_y", "target_z", "target_distance", "mavlink_sent")


class LandingTargetSink:
    """The pad relative to the vehicle in frame (body_frd, local_frd, local_ned) for every
    accepted pose; link (None: poses.csv only) gets a LANDING_TARGET per frame:
    position_valid 1 with the position, else 0 with the angles (a pose but no attitude for
    local_ned) or nothing (no pose)."""
    columns = COLUMNS

    def __init__(self, mounting: Mounting, frame: str = "body_frd",
                 link: MavlinkLink | None = None):
        self.mounting, self.frame, self.link = mounting, frame, link
        self.no_attitude = 0

    def send(self, frame: CapturedFrame, pose: np.ndarray | None,
             attitude: np.ndarray | None) -> list:
        target = None
        if pose is not None:
            vehicle = self.link.attitude() if self.link is not None else None
            args = (pose[I["fwd"]], pose[I["side"]], pose[I["vert"]], pose[I["yaw"]],
                    attitude[0], attitude[1], self.mounting)
            target = landing_target(*args, self.frame, vehicle)
            if target is None:  # local_ned before the vehicle's attitude and position
                self.no_attitude += 1
                angles_only = landing_target(*args, "body_frd", vehicle)
        sent = ""
        if self.link is not None:
            if pose is not None and target is None:
                ok = self.link.send_landing_target(frame.capture_unix_us, angles_only, False)
            else:
                ok = self.link.send_landing_target(frame.capture_unix_us, target,
                                                   target is not None)
            sent = int(ok)
        if target is None:
            return ["", "", "", "", sent]
        return [f"{v:.17g}" for v in (*target.p, target.distance)] + [sent]

    def summary(self) -> dict:
        out = {"target_frame": self.frame, "pad_offset_m": list(self.mounting.pad_offset_m),
               "camera": "level" if self.mounting.level
               else f"fixed, pitch {self.mounting.pitch_deg:g} deg"}
        if self.link is not None:
            out["mavlink"] = {"url": self.link.url, **self.link.stats.as_dict(),
                              "no_attitude": self.no_attitude}
        return out
