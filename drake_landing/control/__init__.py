"""Control: the flight modes and the gain-scheduled PID outer loop.

- ``ScheduledPid`` (``scheduled_pid``): input ``cue_pose`` (and ``applied_command``,
  ``overridden``, ``uav_state``, ``setpoint_offset``, ``frame_age``); outputs
  ``pid_command`` (4, %), ``diagnostics``, ``platform_velocity``, ``disturbance_tilt``.
  Its law (``pid_update``) and the PID step (``pid``) are pure functions.
- ``FlightModeSelector`` (``flight_mode_selector``): take-off, scanning, tracking and the
  safety modes (directional approach, collision prevention, landing); inputs ``cue_pose``,
  ``pid_command``, ``uav_state`` (and the relative-state estimator's ``cue_prediction``,
  ``platform_motion``, ``deck_heave``); outputs ``command`` (to the autopilot),
  ``overridden``, ``mode``, ``timing``. Its logic is pure (``flight_modes``; escaping a
  braking platform by its stopping distance, ``collision``).
- ``settings``: ``controller``, the open-loop ``commands`` and ``control``.

May import: drake_landing.estimation, drake_landing.cue_pose, drake_landing.camera,
drake_landing.world, drake_landing.cues, drake_landing.vehicle, drake_landing.common.
"""
