"""The UAV's vectors by name (pure): its state, and its odometry as the autopilot reports
it (:mod:`drake_landing.common.named_vector`)."""

from drake_landing.common.named_vector import named_vector

# The UAV's state: its position p_WB (m), roll, pitch, yaw (rad, Drake's RollPitchYaw),
# velocity v_WB (m/s, world) and body rates w_WB_B (rad/s).
UavState = named_vector("UavState", [
    "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "wx", "wy", "wz"],
    spans={"p_WB": ("x", "z"), "rpy": ("roll", "yaw"), "v_WB": ("vx", "vz"),
           "w_WB_B": ("wx", "wz")})
STATE_SIZE = UavState.size

# The odometry: roll, pitch, yaw (rad), vx, vy, vz (m/s, odometry frame), altitude (m).
ODOMETRY_FIELDS = ("roll", "pitch", "yaw", "vx", "vy", "vz", "altitude")
Odometry = named_vector("Odometry", ODOMETRY_FIELDS, spans={"v": ("vx", "vz")})
ODOMETRY_SIZE = Odometry.size
