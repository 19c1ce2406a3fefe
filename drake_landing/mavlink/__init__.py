"""MAVLink: the estimate handed to an autopilot as ``LANDING_TARGET`` messages.

- ``target``: the pad relative to the vehicle from the cue's pose, the camera's mounting
  and the pad's offset from the cue, in ``MAV_FRAME_BODY_FRD``, ``LOCAL_FRD`` or
  ``LOCAL_NED``, with ArduPilot's angles (pure NumPy);
- ``link`` (``MavlinkLink``): a MAVLink 2 link (pymavlink, the ``[mavlink]`` extra): the
  heartbeat, one ``LANDING_TARGET`` per estimate, the vehicle's ``ATTITUDE`` read back,
  failures counted and never raised;
- ``sender`` (``LandingTargetSender``): a LeafSystem sending the in-loop estimate from a
  simulation; inputs ``cue_pose``, ``uav_state``.

May import: drake_landing.field, drake_landing.cue_pose, drake_landing.camera,
drake_landing.world, drake_landing.common.
"""
