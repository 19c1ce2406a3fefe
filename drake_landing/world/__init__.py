"""World: the moving platform (a ground vehicle on a straight, S-pattern or circular path,
stationary, or a ship in a seaway), its geometry and the wind.

- ``platform_path`` and ``sea_state``: pure: the pad's pose and velocity over time, the
  NATO sea states as a seeded wave spectrum through the hull's responses.
- ``PlatformTrajectory`` (``platform_trajectory``): outputs ``platform_state`` (12: pad
  position, heading, velocity, yaw rate, deck roll and pitch and their rates) and ``X_WP``.
- ``platform_model``: the platform's SDFormat model (``models/ground_vehicle.sdf``,
  ``models/ship.sdf``) sized to a scenario: the scene's geometry and the touchdown's
  contact; ``deck_model``: a plain deck plate (``models/deck.sdf``) for the contact checks.
- ``PlatformGeometry`` (``platform_geometry``): input ``platform_state``; output
  ``geometry_pose`` (the platform model's visuals and the cue on SceneGraph).
- ``Wind`` (``wind``): output ``wind_velocity`` (3, m/s): steady plus seeded gusts.
- ``ground``: the ground plane and the world's lights.
- ``settings``: ``platform`` and ``wind``, and the platform kinds' own defaults.

May import: drake_landing.cues, drake_landing.vehicle, drake_landing.common.
"""
