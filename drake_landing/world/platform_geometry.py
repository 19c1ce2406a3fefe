"""The vehicle, the landing pad and the checkerboard cue, posed by the platform state."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, GeometryFrame, Mesh, Rgba
from pydrake.math import RigidTransform

from drake_landing.common.geometry_util import FramePoseSource, add_visual, model_visuals
from drake_landing.common.paths import MODELS_PACKAGE, resolve_model_url
from drake_landing.cues import model as cue_model
from drake_landing.cues.registry import make_cue
from drake_landing.cues.settings import CueConfig
from drake_landing.world.platform_model import (
    PLATFORM_BODY,
    platform_model_text,
    platform_parts,
)
from drake_landing.world.platform_path import PLATFORM_STATE_SIZE
from drake_landing.world.platform_trajectory import X_WP_from_state, X_WQ_from_state
from drake_landing.world.settings import PlatformConfig

DISTRACTOR_URL = f"package://{MODELS_PACKAGE}/distractor_board.obj"
# The platform's own colours are its model's (models/ground_vehicle.sdf, models/ship.sdf):
# light surfaces next to the board keep the contrast the chessboard detector needs.
POST_RGBA = Rgba(0.35, 0.35, 0.35, 1.0)  # the fault layer's occluding bar, a bare post
LABEL_PLATFORM, LABEL_PAD, LABEL_CUE = 2, 3, 4


class PlatformGeometry(FramePoseSource):
    """Registers the platform's model (drake_landing.world.platform_model: a deck on a
    body, or a ship's flight deck on its hull with a hangar forward, and the 3 x 3 ft pad;
    with platform.show_vehicle false only the cue's post) with SceneGraph on the frame P
    (pad centre on the
    pad surface), the cue board on its own frame Q (on the deck, or on its stabilised
    mount: cue.stabilized), the pad marker printed on the pad (guidance.kind pad_marker or
    fused), and poses them.

    .. pydrake_system::

        name: PlatformGeometry
        input_ports:
        - platform_state
        output_ports:
        - geometry_pose

    - ``platform_state`` (12): from :class:`PlatformTrajectory`.
    - ``geometry_pose``: connect to SceneGraph's source pose input.
    """

    def __init__(self, scene_graph, platform: PlatformConfig, cue: CueConfig,
                 occlusion_fraction: float = 0.0, distractor: bool = False,
                 pad_marker: CueConfig | None = None):
        super().__init__(scene_graph, "platform", "platform", "platform_state",
                         PLATFORM_STATE_SIZE)
        self._cue = cue
        self._cue_frame_id = scene_graph.RegisterFrame(self._source_id, GeometryFrame("cue"))
        self._register(scene_graph, platform, cue)
        if pad_marker is not None:  # printed on the pad: on P, where Q would be on the deck
            X_PQ = cue_model.X_PQ(pad_marker)
            for v in make_cue(pad_marker).visuals():
                add_visual(scene_graph, self._source_id, self._frame_id, v.name, v.shape,
                           X_PQ @ v.X_QG, v.rgba, label=LABEL_PAD)
        self._register_faults(scene_graph, cue, occlusion_fraction, distractor)

    def _register_faults(self, sg, cue: CueConfig, occlusion_fraction: float,
                         distractor: bool) -> None:
        """The fault layer's scene (faults.occlusion_fraction, faults.distractor): a vertical
        bar in front of the cue covering occlusion_fraction of its pattern's width, and a
        5 x 5 distractor board beside it."""
        src, frame = self._source_id, self._cue_frame_id
        X_PQ = RigidTransform()  # on the cue's own frame
        panel = cue_model.panel_size_m(cue)
        if occlusion_fraction > 0:
            width = occlusion_fraction * make_cue(cue).pattern_width_m
            thickness = 0.02
            add_visual(sg, src, frame, "occluding_bar", Box(width, panel, thickness),
                       X_PQ @ RigidTransform([0, 0, -cue_model.OCCLUSION_OFFSET_M
                                              - thickness / 2]), POST_RGBA,
                       label=LABEL_PLATFORM)
        if distractor:
            side = (cue_model.DISTRACTOR_SQUARES + 2 * cue_model.MARGIN_SQUARES) * cue.square_m
            X_PD = X_PQ @ RigidTransform(list(cue_model.DISTRACTOR_OFFSET_Q))
            add_visual(sg, src, frame, "distractor_board",
                       Mesh(resolve_model_url(DISTRACTOR_URL), np.array([side, side, 1.0])),
                       X_PD, None, label=LABEL_PLATFORM)
            add_visual(sg, src, frame, "distractor_backing", Box(side, side, 0.01),
                       X_PD @ RigidTransform([0, 0, 0.035]), POST_RGBA, label=LABEL_PLATFORM)

    def _register(self, sg, platform: PlatformConfig, cue: CueConfig) -> None:
        """The platform model's visuals (platform_model_text: the touchdown's contact model
        too) on P, and the cue's board on Q."""
        src, frame = self._source_id, self._frame_id
        plugin = make_cue(cue)
        if platform.show_vehicle:
            text = platform_model_text(platform, cue, plugin.panel_size_m)
            for v in model_visuals(text, PLATFORM_BODY):
                add_visual(sg, src, frame, v.name, v.shape, v.X_BG, v.rgba,
                           label=LABEL_PAD if v.name == "pad" else LABEL_PLATFORM)
        elif (post := platform_parts(platform, cue, plugin.panel_size_m).get("cue_post")):
            size, centre = post
            add_visual(sg, src, frame, "cue_post", Box(*size), RigidTransform(list(centre)),
                       POST_RGBA, label=LABEL_PLATFORM)
        for v in plugin.visuals():  # the board (and its backing) on the cue frame
            add_visual(sg, src, self._cue_frame_id, v.name, v.shape, v.X_QG, v.rgba,
                       label=LABEL_CUE)

    def platform_state_input_port(self):
        return self._input

    @property
    def cue_frame_id(self):
        """The SceneGraph frame of the cue board."""
        return self._cue_frame_id

    def pose_from_input(self, value) -> RigidTransform:
        """X_WP from the platform state."""
        return X_WP_from_state(value)

    def _calc_geometry_pose(self, context, output):
        value = self._input.Eval(context)
        poses = output.get_mutable_value()
        poses.set_value(self._frame_id, X_WP_from_state(value))
        poses.set_value(self._cue_frame_id, X_WQ_from_state(value, self._cue))
