"""The landing pad relative to the vehicle, from the cue's pose: what a ``LANDING_TARGET``
carries (pure NumPy, no Drake system, no link).

Frames (Drake's notation ``p_AB_F``: the position of B from A expressed in F):

- Q, the cue: origin at the centre of its point grid, x right, y down, z away from the
  camera (into the board), as the estimator reports it (:mod:`~drake_landing.cue_pose.pose`);
- C, the camera: OpenCV's x right, y down, z along the optical axis;
- B, the vehicle's body, FRD (x forward, y right, z down), MAVLink's ``MAV_FRAME_BODY_FRD``;
- L, the vehicle-carried level frame: FRD turned by the vehicle's heading only (MAVLink's
  ``MAV_FRAME_LOCAL_FRD``, the frame of a level-stabilised camera, as in the simulator);
- N, the autopilot's local NED frame (``MAV_FRAME_LOCAL_NED``; PX4 reads the target's
  position there from the local origin: the vehicle's own position is added);
- P, the pad: its centre, x along the cue's forward, y right, z down.

ArduPilot reads ``x, y, z`` divided by ``distance`` as the line of sight, or, with
``position_valid = 0``, the angles as the vector ``(-tan(angle_y), tan(angle_x), 1)``: the
angles here follow that convention (a downward camera's image offsets), so both agree.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_landing.cue_pose.pose import rotation_from_yaw_pitch_roll
from drake_landing.world.sea_state import rotation_rpy

FRAMES = ("body_frd", "local_frd", "local_ned")
MAV_FRAME = {"local_ned": 1, "body_frd": 12, "local_frd": 20}  # MAVLink's MAV_FRAME values
# The camera's axes (right, down, forward) in an FRD frame; the same matrix gives the pad's
# FRD axes in the cue frame Q (forward = Q's z, right = Q's x, down = Q's y).
R_FRD_RDF = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
R_QP = R_FRD_RDF.T


@dataclass(frozen=True)
class Attitude:
    """The vehicle's attitude (rad, MAVLink ``ATTITUDE``: R_NB = Rz(yaw) Ry(pitch) Rx(roll))
    and, when known, its position in the local NED frame (m, ``LOCAL_POSITION_NED``)."""
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    p_N: tuple[float, float, float] | None = None

    @property
    def R_LB(self) -> np.ndarray:
        return rotation_rpy(self.roll, self.pitch, 0.0)


@dataclass(frozen=True)
class Mounting:
    """The camera on the vehicle: level-stabilised (a gimbal following the heading, as the
    simulator's) or fixed at pitch_deg (+ up, -90 straight down) on the body; p_BC_m its
    position from the vehicle's origin in FRD, m. The pad's offset from the cue: p_QP_m
    (forward, right, down in the cue's frame, m; the shipped platform: 1 m nearer the
    camera than the board and 0.25 m below its centre). body_pose: the pose given is the
    body's (the estimator solved in its frame), not the camera's."""
    level: bool = True
    pitch_deg: float = 0.0
    p_BC_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    pad_offset_m: tuple[float, float, float] = (-1.0, 0.0, 0.25)
    # The estimator's attitude is the body's, not the camera's (its solve knew the pitch:
    # camera.mount body, camera.pitch_deg; a camera looking straight down).
    body_pose: bool = False

    def __post_init__(self):
        for name in ("p_BC_m", "pad_offset_m"):
            value = getattr(self, name)
            if len(value) != 3 or not all(math.isfinite(v) for v in value):
                raise ValueError(f"{name} must be three finite numbers (got {value!r})")
        if not (math.isfinite(self.pitch_deg) and -90.0 <= self.pitch_deg <= 90.0):
            raise ValueError(f"the camera's pitch must be -90..90 deg (got {self.pitch_deg:g})")

    @property
    def p_QP(self) -> np.ndarray:
        fwd, right, down = self.pad_offset_m
        return np.array([right, down, fwd])

    @property
    def R_MC(self) -> np.ndarray:
        """The camera in its mount frame M (L for a level camera, B for a fixed one; the
        body's own right-down-forward axes when the pose is the body's)."""
        if self.level or self.body_pose:
            return R_FRD_RDF
        return rotation_rpy(0.0, math.radians(self.pitch_deg), 0.0) @ R_FRD_RDF


@dataclass(frozen=True)
class LandingTarget:
    """One ``LANDING_TARGET``'s geometry: the pad's position (m) and orientation in frame,
    its distance and ArduPilot's angles (rad)."""
    frame: str
    p: np.ndarray  # (3,) x, y, z
    q: np.ndarray  # (4,) w, x, y, z
    distance: float
    angle_x: float
    angle_y: float


def pad_in_camera(fwd: float, side: float, vert: float, yaw: float, roll: float,
                  pitch: float, mounting: Mounting) -> tuple[np.ndarray, np.ndarray]:
    """(p_CP_C, R_CP): the pad from the camera, from the estimator's pose (fwd, side, vert
    from the camera to the cue in the cue frame; yaw, pitch, roll of the camera relative
    to the cue, zero roll and pitch from the level-camera solve)."""
    R_QC = rotation_from_yaw_pitch_roll(yaw, pitch, roll)
    p_QC = -np.array([side, vert, fwd])
    return R_QC.T @ (mounting.p_QP - p_QC), R_QC.T @ R_QP


def landing_target(fwd: float, side: float, vert: float, yaw: float, roll: float,
                   pitch: float, mounting: Mounting, frame: str = "body_frd",
                   attitude: Attitude | None = None) -> LandingTarget | None:
    """The pad relative to the vehicle in frame (FRAMES). A level camera's vector goes to
    the body by the vehicle's roll and pitch, a fixed camera's to the level frame by them:
    without attitude those are taken as zero; local_ned needs the attitude and the
    vehicle's local position (None without them)."""
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {', '.join(FRAMES)} (got {frame!r})")
    p_CP, R_CP = pad_in_camera(fwd, side, vert, yaw, roll, pitch, mounting)
    R_LB = np.eye(3) if attitude is None else attitude.R_LB
    # The pad from the vehicle's origin, in the mount frame M, then in L.
    p_BC = np.asarray(mounting.p_BC_m, float)
    if mounting.level:
        p_L, R_LP = R_LB @ p_BC + mounting.R_MC @ p_CP, mounting.R_MC @ R_CP
    else:
        p_L, R_LP = R_LB @ (p_BC + mounting.R_MC @ p_CP), R_LB @ mounting.R_MC @ R_CP
    if frame == "body_frd":
        p, R = R_LB.T @ p_L, R_LB.T @ R_LP
    elif frame == "local_frd":
        p, R = p_L, R_LP
    else:
        if attitude is None or attitude.p_N is None:
            return None
        R_NL = rotation_rpy(0.0, 0.0, attitude.yaw)
        p, R = R_NL @ p_L + np.asarray(attitude.p_N, float), R_NL @ R_LP
    # ArduPilot's angles: the line of sight from the vehicle in its body frame.
    los_B = R_LB.T @ p_L
    return LandingTarget(frame=frame, p=p, q=quaternion(R),
                         distance=float(np.linalg.norm(p_L)),
                         angle_x=math.atan2(los_B[1], los_B[2]),
                         angle_y=math.atan2(-los_B[0], los_B[2]))


def quaternion(R: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix, w >= 0 (Shepperd's method: the largest of the
    four squares first, stable near half turns)."""
    t = np.trace(R)
    diag = np.array([t, R[0, 0], R[1, 1], R[2, 2]])
    i = int(np.argmax(diag))
    if i == 0:
        w = math.sqrt(1.0 + t) / 2
        q = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
             (R[1, 0] - R[0, 1]) / (4 * w)]
    else:
        j, k = (i % 3) + 1, ((i + 1) % 3) + 1  # the other two axes, cyclic
        a, b, c = i - 1, j - 1, k - 1
        v = math.sqrt(max(0.0, 1.0 + 2 * R[a, a] - t)) / 2
        q = [0.0] * 4
        q[i] = v
        q[0] = (R[c, b] - R[b, c]) / (4 * v)
        q[j] = (R[b, a] + R[a, b]) / (4 * v)
        q[k] = (R[c, a] + R[a, c]) / (4 * v)
    q = np.asarray(q) / np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def rotation_of(q: np.ndarray) -> np.ndarray:
    """The rotation matrix of a (w, x, y, z) quaternion."""
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
