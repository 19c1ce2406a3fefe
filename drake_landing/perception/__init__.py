"""Perception: the gimballed camera and the cue pose estimator.

The camera (``GimbalFrame``: the UAV's position and yaw, never its roll or pitch; the VTK
``RgbdSensor`` or the render-window ``WindowedCamera``; a real lens with
``LensDistortion``; supersampling with ``ImageDownsampler``; or the synthetic
``KeypointCamera``), the fault layer between camera and estimator (``CameraFaults``), and
the :class:`CuePoseEstimator`: input ``color_image`` or ``keypoints`` (and ``uav_state``,
``frame_info``); outputs ``cue_pose`` (10, the layout in ``cue_pose``), ``raw_cue_pose``,
``cue_box``, ``frame_age``, ``cue_points``, ``cue_attitude``. Its pure parts: the camera
model (``camera_model``, ``lens``), the pose solve (``pose``: PnP, the level-camera 4-DoF
solve), the filter (``pose_filter``), the fault models (``faults``) and the camera
calibration (``calibration``). ``footage`` runs the estimator on recorded frames.

May import: drake_landing.world, drake_landing.cues, drake_landing.vehicle,
drake_landing.common.
"""
