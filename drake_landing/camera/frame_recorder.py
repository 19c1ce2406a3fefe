"""Records the estimator's camera frames to a lossless video, one frame per outer-loop tick."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem
from pydrake.systems.sensors import ImageRgba8U

# FFV1 in AVI: lossless (pixel-exact on reading back), so the offline estimator
# (python -m drake_landing.estimate) sees what the in-loop one saw.
FOURCC = "FFV1"


class FrameRecorder(LeafSystem):
    """Writes its image input to a video file every ``period_s``, from t = 0: the frames the
    estimator's update reads at the same ticks (a publish at t sees the state the update at
    t reads).

    .. pydrake_system::

        name: FrameRecorder
        input_ports:
        - color_image

    - ``color_image``: ImageRgba8U.

    Call :meth:`close` after the simulation (the file is complete only then).
    """

    def __init__(self, path: str | Path, period_s: float):
        super().__init__()
        self._path = Path(path)
        if self._path.suffix.lower() != ".avi":
            raise ValueError(f"FrameRecorder writes FFV1 AVI: the file must end in .avi "
                             f"(got {self._path.name!r})")
        self._fps = 1.0 / period_s
        self._input = self.DeclareAbstractInputPort("color_image",
                                                    AbstractValue.Make(ImageRgba8U()))
        self.DeclarePeriodicPublishEvent(period_s, 0.0, self._publish)
        # The writer is an output resource, not state: it does not change what any port
        # computes.
        self._writer = None
        self.frames_written = 0

    def color_image_input_port(self):
        return self._input

    def _publish(self, context):
        rgba = np.asarray(self._input.Eval(context).data)
        if self._writer is None:
            h, w = rgba.shape[:2]
            self._writer = cv2.VideoWriter(str(self._path), cv2.VideoWriter_fourcc(*FOURCC),
                                           self._fps, (w, h))
            if not self._writer.isOpened():
                raise RuntimeError(f"cannot write video {self._path}")
        self._writer.write(cv2.cvtColor(rgba, cv2.COLOR_RGBA2BGR))
        self.frames_written += 1
        return EventStatus.Succeeded()

    def close(self) -> None:
        if self._writer is not None:
            self._writer.release()
            self._writer = None
