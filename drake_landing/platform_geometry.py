"""The vehicle, the landing pad and the checkerboard cue, posed by the platform state."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, Mesh, Rgba
from pydrake.math import RigidTransform

from . import cue_model
from .config import CueConfig, FaultsConfig, PlatformConfig, deck_x_range_m
from .geometry_util import FramePoseSource, add_visual
from .paths import MODELS_PACKAGE, resolve_model_url
from .platform_path import PLATFORM_STATE_SIZE
from .platform_trajectory import X_WP_from_state

CUE_URL = f"package://{MODELS_PACKAGE}/cue_board.obj"
DISTRACTOR_URL = f"package://{MODELS_PACKAGE}/distractor_board.obj"
# Light surfaces next to the board keep the contrast the chessboard detector needs.
DECK_RGBA = Rgba(0.78, 0.78, 0.76, 1.0)
PAD_RGBA = Rgba(0.93, 0.80, 0.55, 1.0)
BODY_RGBA = Rgba(0.35, 0.42, 0.60, 1.0)
POST_RGBA = Rgba(0.35, 0.35, 0.35, 1.0)
LABEL_PLATFORM, LABEL_PAD, LABEL_CUE = 2, 3, 4
PAD_THICKNESS_M = 0.004


class PlatformGeometry(FramePoseSource):
    """Registers the vehicle (a deck on a body), the 3 x 3 ft pad and the cue board with
    SceneGraph on one frame P (pad centre on the pad surface), and poses it.

    .. pydrake_system::

        name: PlatformGeometry
        input_ports:
        - platform_state
        output_ports:
        - geometry_pose

    - ``platform_state`` (8): from :class:`PlatformTrajectory`.
    - ``geometry_pose``: connect to SceneGraph's source pose input.
    """

    def __init__(self, scene_graph, platform: PlatformConfig, cue: CueConfig,
                 faults: FaultsConfig | None = None):
        super().__init__(scene_graph, "platform", "platform", "platform_state",
                         PLATFORM_STATE_SIZE)
        self._register(scene_graph, platform, cue)
        if faults is not None:
            self._register_faults(scene_graph, cue, faults)

    def _register_faults(self, sg, cue: CueConfig, faults: FaultsConfig) -> None:
        """The fault layer's scene: a vertical bar in front of the cue covering
        occlusion_fraction of its squares' width, and a 5 x 5 distractor board beside it."""
        src, frame = self._source_id, self._frame_id
        X_PQ = cue_model.X_PQ(cue)
        panel = cue_model.panel_size_m(cue)
        if faults.occlusion_fraction > 0:
            width = faults.occlusion_fraction * cue_model.SQUARES * cue.square_m
            thickness = 0.02
            add_visual(sg, src, frame, "occluding_bar", Box(width, panel, thickness),
                       X_PQ @ RigidTransform([0, 0, -cue_model.OCCLUSION_OFFSET_M
                                              - thickness / 2]), POST_RGBA,
                       label=LABEL_PLATFORM)
        if faults.distractor:
            side = (cue_model.DISTRACTOR_SQUARES + 2 * cue_model.MARGIN_SQUARES) * cue.square_m
            X_PD = X_PQ @ RigidTransform(list(cue_model.DISTRACTOR_OFFSET_Q))
            add_visual(sg, src, frame, "distractor_board",
                       Mesh(resolve_model_url(DISTRACTOR_URL), np.array([side, side, 1.0])),
                       X_PD, None, label=LABEL_PLATFORM)
            add_visual(sg, src, frame, "distractor_backing", Box(side, side, 0.01),
                       X_PD @ RigidTransform([0, 0, 0.035]), POST_RGBA, label=LABEL_PLATFORM)

    def _register(self, sg, platform: PlatformConfig, cue: CueConfig) -> None:
        src, frame = self._source_id, self._frame_id
        _, deck_front = deck_x_range_m(platform)
        length, width, height = (platform.vehicle_length_m, platform.vehicle_width_m,
                                 platform.deck_height_m)
        deck_top = -PAD_THICKNESS_M
        if height > 0 and platform.show_vehicle:
            deck_thickness = min(0.05, height)
            add_visual(sg, src, frame, "deck", Box(length, width, deck_thickness),
                       RigidTransform([deck_front - length / 2, 0, deck_top - deck_thickness / 2]),
                       DECK_RGBA, label=LABEL_PLATFORM)
            body_height = height - deck_thickness - 0.25
            if body_height > 0.05:  # A body under the deck, with ground clearance.
                add_visual(sg, src, frame, "body", Box(length, width * 0.95, body_height),
                           RigidTransform([deck_front - length / 2, 0,
                                           deck_top - deck_thickness - body_height / 2]),
                           BODY_RGBA, label=LABEL_PLATFORM)
        if platform.show_vehicle:
            add_visual(sg, src, frame, "pad", Box(platform.pad_size_m, platform.pad_size_m,
                                                  PAD_THICKNESS_M),
                       RigidTransform([0, 0, -PAD_THICKNESS_M / 2]), PAD_RGBA, label=LABEL_PAD)

        panel = cue_model.panel_size_m(cue)
        X_PQ = cue_model.X_PQ(cue)
        add_visual(sg, src, frame, "cue_board",
                   Mesh(resolve_model_url(CUE_URL), np.array([panel, panel, 1.0])),
                   X_PQ, None, label=LABEL_CUE)
        # A backing panel 3 cm behind the board (nearer, the depth buffer cannot separate
        # it from the board at 30 m and it shows through the texture).
        backing = 0.01
        add_visual(sg, src, frame, "cue_backing", Box(panel, panel, backing),
                   X_PQ @ RigidTransform([0, 0, 0.03 + backing / 2]), POST_RGBA,
                   label=LABEL_CUE)
        post_bottom = -height
        post_top = cue.height_m - panel / 2
        if post_top - post_bottom > 0.01:
            add_visual(sg, src, frame, "cue_post", Box(0.05, 0.05, post_top - post_bottom),
                       RigidTransform([cue.forward_offset_m + 0.07, 0,
                                       (post_top + post_bottom) / 2]),
                       POST_RGBA, label=LABEL_PLATFORM)

    def platform_state_input_port(self):
        return self._input

    def pose_from_input(self, value) -> RigidTransform:
        """X_WP from the platform state."""
        return X_WP_from_state(value)
