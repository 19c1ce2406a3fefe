"""The Drake system that resamples a rendered pinhole canvas through a real lens (see
:mod:`drake_landing.camera.lens` for the model)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageRgba8U

from drake_landing.camera.lens import DistortionRemap, LensCanvas


class LensDistortion(LeafSystem):
    """Applies a calibrated lens's distortion to the rendered pinhole canvas.

    .. pydrake_system::

        name: LensDistortion
        input_ports:
        - canvas
        output_ports:
        - color_image

    - ``canvas``: ImageRgba8U, the pinhole render of :func:`lens_canvas`'s canvas (at the
      estimator's resolution: after any supersampling's averaging).
    - ``color_image``: ImageRgba8U, width x height, as the calibrated camera sees it.
    """

    def __init__(self, lens: LensCanvas):
        super().__init__()
        self._remap = DistortionRemap(lens)
        w, h = lens.width, lens.height
        self._canvas = self.DeclareAbstractInputPort("canvas", AbstractValue.Make(ImageRgba8U()))
        self._image = self.DeclareAbstractOutputPort(
            "color_image", lambda: AbstractValue.Make(ImageRgba8U(w, h)), self._calc)

    def canvas_input_port(self):
        return self._canvas

    def color_image_output_port(self):
        return self._image

    def _calc(self, context, output):
        canvas = np.asarray(self._canvas.Eval(context).data)
        output.get_mutable_value().mutable_data[:] = self._remap.apply(canvas)
