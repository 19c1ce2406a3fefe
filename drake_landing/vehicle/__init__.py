"""Vehicle: the UAV (a Parrot Anafi class quadrotor) and its inner-loop autopilot.

- ``dynamics``: pure equations of motion (rigid body, rotor thrusts and yaw torque, drag),
  the drag coefficients and the rotor mixer.
- ``UavPlant`` (``plant``): input ports ``rotor_thrusts`` (4, N), ``external_force`` (3, N),
  ``wind_velocity`` (3, m/s); output ``state`` (12: position, roll-pitch-yaw, velocity,
  body rates). Scalar-convertible, so ``Linearize`` works on it.
- ``Autopilot`` (``autopilot``): input ``command`` (4, -100..100 %: roll, pitch, yaw,
  throttle) and ``state``; output ``rotor_thrusts``.
- ``UavGeometry`` (``geometry``): input ``uav_state``; output ``geometry_pose`` (the
  illustration on SceneGraph).
- ``settings``: ``uav`` and ``autopilot`` (:class:`UavParams`, :class:`AutopilotParams`).

May import: drake_landing.common.
"""
