"""The simulated camera chain: from the scene to the frames the estimator reads.

``GimbalFrame`` (the camera follows the UAV's position and yaw, never its roll or pitch),
Drake's VTK ``RgbdSensor`` (``renderer``) or the render-window ``WindowedCamera``, a real
lens's image with ``LensDistortion`` (the lens model in ``lens``), supersampling with
``ImageDownsampler``, the sensor's blur and noise (``CameraSensor``), or the synthetic
``KeypointCamera``; the frame faults between camera and estimator (``CameraFaults``, their
models in ``faults``) and the ``FrameRecorder``. Their pure parts: the pinhole and
distortion model (``camera_model``), the calibration file (``calibration_file``) and the
settings (``settings``: the scenario's ``camera`` and ``faults``).

May import: drake_landing.world, drake_landing.cues, drake_landing.vehicle,
drake_landing.common.
"""
