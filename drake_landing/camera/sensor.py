"""The camera's optics and pixels between the renderer and the estimator: the lens's blur
and the sensor's shot and read noise (a pure function and a thin system).

The noise follows the photon-transfer model of the EMVA 1288 standard: a pixel that
collects ``n`` photo-electrons (the grey level ``mu`` times ``full_well_e / 255``) has a
shot noise of ``sqrt(n)`` electrons, plus a read noise; in grey levels
``sigma(mu) = sqrt(mu * g + (read_noise_e * g) ** 2)`` with ``g = 255 / full_well_e``. A
small-pixel (1.1-1.5 um) CMOS sensor holds about 4000-6000 electrons at full well, which
gives 2-3 grey levels of noise at mid-grey. The lens is a Gaussian point-spread function;
a sigma of 0.5 px is an MTF50 of about 0.37 cycles a pixel, as a sharp small camera lens
measures. The fault layer (``faults.*``) stays for what goes beyond nominal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageRgba8U

from drake_landing.common.rng import StreamRng
from drake_landing.common.seeded import SeededSystem

_TAG_SENSOR = 0x5E


@dataclass(frozen=True)
class SensorParams:
    """The optics' blur (Gaussian sigma, px) and the pixels' full-well capacity and read
    noise (electrons; full_well_e 0: no noise)."""
    blur_sigma_px: float = 0.0
    full_well_e: float = 0.0
    read_noise_e: float = 0.0

    @property
    def active(self) -> bool:
        return self.blur_sigma_px > 0 or self.full_well_e > 0


def noise_sigma_dn(grey_level: np.ndarray | float, params: SensorParams) -> np.ndarray:
    """The noise's standard deviation (grey levels) at a grey level (0-255)."""
    g = 255.0 / params.full_well_e
    return np.sqrt(np.asarray(grey_level, float) * g + (params.read_noise_e * g) ** 2)


def expose(rgb: np.ndarray, params: SensorParams, rng: np.random.Generator) -> np.ndarray:
    """An (H, W, C) uint8 image as the camera delivers it: blurred by the lens, then each
    pixel's photon and read noise, rounded to 8 bits."""
    out = rgb
    if params.blur_sigma_px > 0:
        out = cv2.GaussianBlur(out, (0, 0), params.blur_sigma_px,
                               borderType=cv2.BORDER_REPLICATE)
    if params.full_well_e > 0:
        mu = out.astype(np.float32)
        g = np.float32(255.0 / params.full_well_e)
        # sigma = sqrt(mu g + (read g)^2); mu + sigma n + 0.5, clipped: in place (the
        # temporaries of the plain expression cost as much as the normals).
        noise = rng.standard_normal(mu.shape, dtype=np.float32)
        sigma = np.multiply(mu, g)
        sigma += np.float32((params.read_noise_e * g) ** 2)
        np.sqrt(sigma, out=sigma)
        noise *= sigma
        mu += noise
        mu += np.float32(0.5)
        np.clip(mu, 0, 255, out=mu)
        out = mu.astype(np.uint8)
    return out


class CameraSensor(SeededSystem, LeafSystem):
    """Applies :func:`expose` to the colour image, with noise drawn from (seed, frame index),
    so a run is reproducible and a frame's noise does not depend on how often it is read.
    Behind a render window only the window (grown by the blur's reach) is exposed: the sky
    around it is the WindowedCamera's fill, which the estimator never reads.

    .. pydrake_system::

        name: CameraSensor
        input_ports:
        - image_in
        - render_window (optional)
        output_ports:
        - image_out

    - ``image_in``: ImageRgba8U, the rendered (and averaged, and distorted) frame.
    - ``render_window`` (4): ``[x0, y0, x1, y1]`` of the rendered pixels in the render's
      image (``window_factor`` times this one's); unconnected: the whole frame.
    - ``image_out``: ImageRgba8U of the same size.
    """

    def __init__(self, params: SensorParams, seed: int, period_s: float, width: int,
                 height: int, window_factor: int = 1):
        super().__init__()
        self._params, self._period = params, float(period_s)
        self._declare_seed(seed)
        self._rng = StreamRng()  # default_rng([seed, frame, tag])'s draws
        self._factor = int(window_factor)
        self._input = self.DeclareAbstractInputPort("image_in",
                                                    AbstractValue.Make(ImageRgba8U()))
        self._window = self.DeclareVectorInputPort("render_window", 4)
        self._output = self.DeclareAbstractOutputPort(
            "image_out", lambda: AbstractValue.Make(ImageRgba8U(width, height)), self._calc)

    def image_in_input_port(self):
        return self._input

    def render_window_input_port(self):
        return self._window

    def image_out_output_port(self):
        return self._output

    def _calc(self, context, output):
        src = np.asarray(self._input.Eval(context).data)
        h, w = src.shape[:2]
        x0, y0, x1, y1 = 0, 0, w, h
        if self._window.HasValue(context):
            reach = int(math.ceil(3 * self._params.blur_sigma_px)) + 1
            win = self._window.Eval(context) / self._factor
            x0, y0 = max(0, int(win[0]) - reach), max(0, int(win[1]) - reach)
            x1, y1 = min(w, int(math.ceil(win[2])) + reach), min(h, int(math.ceil(win[3])) + reach)
        frame = int(round(context.get_time() / self._period))
        rng = self._rng.seeded([self.seed(context), frame, _TAG_SENSOR])
        image = output.get_mutable_value()
        if image.width() != w or image.height() != h:
            image.resize(w, h)
        pixels = image.mutable_data
        pixels[:] = src
        if x1 > x0 and y1 > y0:
            pixels[y0:y1, x0:x1, :3] = expose(src[y0:y1, x0:x1, :3], self._params, rng)
