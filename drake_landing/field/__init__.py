"""The tools for real footage and live video: the estimator away from the simulator.

Camera calibration from chessboard views (``calibration``, ``python -m
drake_landing.calibrate``), recorded footage (``footage``: folders of images and videos,
each frame's pose), live capture (``live``: a camera or stream read on a thread, frames
that break kept as rows), the estimate loop (``estimate_run``, ``python -m
drake_landing.estimate``) and the image files (``images``).

May import: drake_landing.cue_pose, drake_landing.camera, drake_landing.world,
drake_landing.cues, drake_landing.vehicle, drake_landing.common.
"""
