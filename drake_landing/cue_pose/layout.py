"""The layout of the estimator's ``cue_pose`` output, the vector every controller reads.

``cue_pose`` (10): ``valid`` (1 when this tick's estimate is usable), ``fwd``, ``side``,
``vert`` (m, from the camera to the cue origin in the cue frame: the paper's distances),
``yaw`` (rad, the camera's heading relative to the cue's normal, positive to the right),
``filter_active`` (1 once the filter's window is full), ``px_offset_x``, ``px_offset_y``
(the detected points' centre from the image centre, fractions of width and height),
``corner_count`` (points used) and ``reprojection_error_px`` (RMS).
"""


from drake_landing.common.named_vector import named_vector

CUE_POSE_FIELDS = ("valid", "fwd", "side", "vert", "yaw", "filter_active", "px_offset_x",
                   "px_offset_y", "corner_count", "reprojection_error_px")
# A view of a cue_pose vector by name (``CuePoseVector(v).fwd``); ``.pose`` is
# [fwd, side, vert, yaw] and ``.image`` the four image fields from px_offset_x on.
CuePoseVector = named_vector("CuePoseVector", CUE_POSE_FIELDS,
                             spans={"pose": ("fwd", "yaw"),
                                    "image": ("px_offset_x", "reprojection_error_px")})
CUE_POSE_SIZE = CuePoseVector.size
