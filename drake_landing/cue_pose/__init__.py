"""The cue pose estimator: frames (or keypoints) in, the cue's pose relative to the camera out.

:class:`~drake_landing.cue_pose.estimator.CuePoseEstimator`: input ``color_image`` or
``keypoints`` (and ``uav_state``, ``frame_info``); outputs ``cue_pose`` (10, the layout in
``layout``), ``raw_cue_pose``, ``cue_box``, ``frame_age``, ``cue_points``, ``cue_attitude``.
Its pure parts: the detection glue (``estimator.measure_frame``, the cue plug-ins'
detectors in :mod:`drake_landing.cues`), the pose solve (``pose``: PnP, the level camera's
4-DoF solve; compiled in ``pose_kernel``), the filter (``pose_filter``; ``filter_kernel``)
and the settings (``settings``: the scenario's ``estimator``).

May import: drake_landing.camera, drake_landing.world, drake_landing.cues,
drake_landing.vehicle, drake_landing.common.
"""
