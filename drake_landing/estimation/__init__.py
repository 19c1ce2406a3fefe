"""Estimation: the platform relative to the UAV (``estimator.filter: kalman``).

- ``RelativeStateEstimator`` (``relative_state_estimator``): inputs ``measurement`` (the
  cue pose estimator's ``raw_cue_pose``), ``measurement_time`` (its ``raw_capture_time``),
  ``odometry`` (the UAV's own, ``drake_landing.vehicle.odometry``); outputs ``cue_pose``
  (predicted to now), ``platform_motion``, ``disturbance_accel``, ``cue_prediction``,
  ``kf_log``, ``deck_heave``. Its filter (``relative_state``: an extended Kalman filter
  with delayed fusion, gating and the mirrored branch; ``camera_noise``, the frame's
  mirror; ``deck_wave``, a moving deck's oscillation; ``platform_motion``, what the
  controllers read from it) is pure.
- ``deck_prediction`` (pure): the deck's heave, roll or pitch forecast a few seconds
  ahead with its confidence from the UAV's own samples (an autoregressive model fitted
  online by recursive least squares).
- ``settings``: ``kalman``.

May import: drake_landing.cue_pose, drake_landing.camera, drake_landing.world, drake_landing.cues,
drake_landing.vehicle, drake_landing.common.
"""
