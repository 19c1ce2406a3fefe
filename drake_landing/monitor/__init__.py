"""Monitor: touchdown, judged from the ground truth.

``LandingMonitor`` (``landing_monitor``): inputs ``uav_state`` and ``platform_state``; a
witness function ends the run at first contact with the pad, the deck (along a rolled and
pitched deck's normal on a ship), the ground or the cue, and the landing is evaluated
(error in the platform frame, closing speed against the deck's point under the UAV, the
deck's attitude, the safe-touchdown limits). ``settings``: ``landing``.

May import: drake_landing.cue_pose, drake_landing.camera, drake_landing.world, drake_landing.cues,
drake_landing.vehicle, drake_landing.common.
"""
