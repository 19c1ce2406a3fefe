"""The camera fault layer: lost, late and degraded frames between a camera and the estimator."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageRgba8U

from drake_landing.camera import faults
from drake_landing.camera.settings import FaultsConfig
from drake_landing.common.seeded import SeededSystem
from drake_landing.cues.corner_detection import N_CORNERS
from drake_landing.cues.registry import make_cue
from drake_landing.vehicle.dynamics import STATE_SIZE
from drake_landing.world.platform_path import PLATFORM_STATE_SIZE
from drake_landing.world.platform_trajectory import X_WQ_from_state


class FrameBuffer:
    """The frames captured at past ticks: (frame index, read-only value, blur px) entries,
    oldest first. Immutable, so Drake's copies of the state (a deepcopy for Python values)
    share the frames instead of copying megabytes of pixels every tick."""

    def __init__(self, entries: tuple = ()):
        self.entries = entries

    def __deepcopy__(self, memo):
        return FrameBuffer(self.entries)

    def get(self, frame: int):
        for index, value, blur in self.entries:
            if index == frame:
                return value, blur
        return None

    def with_frame(self, frame: int, value, blur, keep: int) -> FrameBuffer:
        value = np.array(value, copy=True)
        value.flags.writeable = False
        kept = tuple(e for e in self.entries if e[0] > frame - keep)
        return FrameBuffer(kept + ((frame, value, blur),))


class CameraFaults(SeededSystem, LeafSystem):
    """Applies ``faults`` to the frames on their way to the estimator, on the outer-loop
    tick: frame drops and blackouts (no frame that tick), constant and random latency
    (whole frames; a late frame never overtakes a newer one), and for images the camera's
    degradations (:func:`drake_landing.camera.faults.degrade_image`: motion blur from the UAV's
    velocity relative to the cue, exposure, Gaussian and salt-and-pepper noise, JPEG). A tick
    without a frame delivers a black image, or all-NaN keypoints, which the estimator reports
    as invalid. Seeded from (seed, frame): reproducible.

    .. pydrake_system::

        name: CameraFaults
        input_ports:
        - frame_in
        - uav_state
        - platform_state
        output_ports:
        - frame_out
        - frame_delivered

    - ``frame_in``: ImageRgba8U (kind "image") or the (9, 2) keypoints (kind "keypoints").
    - ``uav_state`` (12), ``platform_state`` (12): for the motion blur (optional otherwise).
    - ``frame_out``: the same type as frame_in.
    - ``frame_delivered`` (2): ``[1 if a frame arrived this tick, the index of the
      captured frame delivered (-1 for none)]``.
    """

    def __init__(self, kind: str, config: FaultsConfig, seed: int, period_s: float,
                 K: np.ndarray | None = None, cue=None, width: int = 0, height: int = 0):
        super().__init__()
        if kind not in ("image", "keypoints"):
            raise ValueError(f"kind must be 'image' or 'keypoints', got {kind!r}")
        self._kind, self._config, self._period = kind, config, period_s
        self._declare_seed(seed)
        self._K = K
        self._cue = cue  # CueConfig, for the motion blur and the keypoints' count
        self._n_points = make_cue(cue).n_points if cue is not None else N_CORNERS
        self._keep = int(round((config.latency_s + config.latency_random_s) / period_s)) + 1
        if kind == "image":
            model = AbstractValue.Make(ImageRgba8U(width, height))
        else:
            model = AbstractValue.Make(np.full((self._n_points, 2), np.nan))
        self._input = self.DeclareAbstractInputPort("frame_in", model)
        self._uav = self.DeclareVectorInputPort("uav_state", STATE_SIZE)
        self._platform = self.DeclareVectorInputPort("platform_state", PLATFORM_STATE_SIZE)
        self._buffer = self.DeclareAbstractState(AbstractValue.Make(FrameBuffer()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._store)
        self._output = self.DeclareAbstractOutputPort(
            "frame_out", lambda: model.Clone(), self._calc_frame)
        self._delivered = self.DeclareVectorOutputPort("frame_delivered", 2,
                                                       self._calc_delivered)

    def frame_in_input_port(self):
        return self._input

    def uav_state_input_port(self):
        return self._uav

    def platform_state_input_port(self):
        return self._platform

    def frame_out_output_port(self):
        return self._output

    def frame_delivered_output_port(self):
        return self._delivered

    def _tick(self, context) -> int:
        return int(round(context.get_time() / self._period))

    def _live(self, context):
        value = self._input.Eval(context)
        return np.asarray(value.data) if self._kind == "image" else np.asarray(value, float)

    def _blur_px(self, context) -> tuple[float, float]:
        if self._kind != "image" or not self._config.motion_blur:
            return 0.0, 0.0
        x = self._uav.Eval(context)
        p = self._platform.Eval(context)
        X_WQ = X_WQ_from_state(p, self._cue)
        yaw = x[5]
        # Camera frame C of the level gimbal: right, down, forward.
        c, s = math.cos(yaw), math.sin(yaw)
        v_rel_W = np.array([x[6] - p[4], x[7] - p[5], x[8] - p[6]])
        v_C = np.array([s * v_rel_W[0] - c * v_rel_W[1], -v_rel_W[2],
                        c * v_rel_W[0] + s * v_rel_W[1]])
        offset = X_WQ.translation() - x[:3]
        depth = c * offset[0] + s * offset[1]
        yaw_rate = x[11]  # body z rate; level-ish flight: the heading rate
        return faults.image_motion_px(self._K, v_C, depth, yaw_rate)

    def _store(self, context, state):
        buffer = context.get_abstract_state(self._buffer).get_value()
        updated = buffer.with_frame(self._tick(context), self._live(context),
                                    self._blur_px(context), self._keep)
        state.get_mutable_abstract_state(self._buffer).set_value(updated)

    def _delivered_index(self, context) -> int | None:
        return faults.delivered_frame(self._config, self.seed(context), self._tick(context),
                                      self._period)

    def _calc_delivered(self, context, output):
        j = self._delivered_index(context)
        output.SetFromVector([0.0 if j is None else 1.0, -1.0 if j is None else float(j)])

    def _calc_frame(self, context, output):
        tick = self._tick(context)
        j = self._delivered_index(context)
        if j is None:
            value, blur = None, (0.0, 0.0)
        elif j == tick:
            value, blur = self._live(context), self._blur_px(context)
        else:
            stored = context.get_abstract_state(self._buffer).get_value().get(j)
            if stored is None:  # older than the buffer (cannot happen: it keeps the max)
                raise RuntimeError(f"CameraFaults: frame {j} is not in the buffer at {tick}")
            value, blur = stored
        if self._kind == "keypoints":
            output.set_value(np.full((self._n_points, 2), np.nan) if value is None
                             else np.array(value, float))
            return
        pixels = output.get_mutable_value().mutable_data
        if value is None:
            pixels[:] = 0
            pixels[:, :, 3] = 255
        elif faults.image_faults_active(self._config):
            pixels[:] = faults.degrade_image(value, self._config, self.seed(context), j,
                                             blur)
        else:
            pixels[:] = value
