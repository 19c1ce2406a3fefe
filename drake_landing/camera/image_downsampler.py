"""Area-averaging downsampler: turns a supersampled render into an anti-aliased image."""

from __future__ import annotations

import cv2
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageRgba8U


class ImageDownsampler(LeafSystem):
    """Averages each factor x factor block of an RGBA image into one pixel (what a real
    sensor's pixel does with the light falling on it; VTK has no anti-aliasing option).

    .. pydrake_system::

        name: ImageDownsampler
        input_ports:
        - image_in
        output_ports:
        - image_out
    """

    def __init__(self, factor: int, width: int, height: int):
        super().__init__()
        if factor < 1:
            raise ValueError(f"factor must be >= 1, got {factor}")
        self._factor, self._width, self._height = factor, width, height
        self._input = self.DeclareAbstractInputPort("image_in", AbstractValue.Make(ImageRgba8U()))
        self._output = self.DeclareAbstractOutputPort(
            "image_out", lambda: AbstractValue.Make(ImageRgba8U(width, height)), self._calc)

    def image_in_input_port(self):
        return self._input

    def image_out_output_port(self):
        return self._output

    def _calc(self, context, output):
        src = np.asarray(self._input.Eval(context).data)
        if src.shape[:2] != (self._height * self._factor, self._width * self._factor):
            raise RuntimeError(f"ImageDownsampler: expected a {self._width * self._factor}x"
                               f"{self._height * self._factor} image, got {src.shape[1]}x"
                               f"{src.shape[0]}")
        small = cv2.resize(src, (self._width, self._height), interpolation=cv2.INTER_AREA)
        image = output.get_mutable_value()
        if image.width() != self._width or image.height() != self._height:
            image.resize(self._width, self._height)
        image.mutable_data[:] = small
