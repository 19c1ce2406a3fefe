"""The vehicle, the landing pad and the checkerboard cue, posed by the platform state."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, GeometryFrame, Mesh, Rgba
from pydrake.math import RigidTransform

from drake_landing.common.geometry_util import FramePoseSource, add_visual
from drake_landing.common.paths import MODELS_PACKAGE, resolve_model_url
from drake_landing.cues import model as cue_model
from drake_landing.cues.registry import make_cue
from drake_landing.cues.settings import CueConfig
from drake_landing.world.platform_path import PLATFORM_STATE_SIZE
from drake_landing.world.platform_trajectory import X_WP_from_state, X_WQ_from_state
from drake_landing.world.settings import PlatformConfig, deck_x_range_m

DISTRACTOR_URL = f"package://{MODELS_PACKAGE}/distractor_board.obj"
# Light surfaces next to the board keep the contrast the chessboard detector needs.
DECK_RGBA = Rgba(0.78, 0.78, 0.76, 1.0)
PAD_RGBA = Rgba(0.93, 0.80, 0.55, 1.0)
BODY_RGBA = Rgba(0.35, 0.42, 0.60, 1.0)
POST_RGBA = Rgba(0.35, 0.35, 0.35, 1.0)
HULL_RGBA = Rgba(0.30, 0.33, 0.36, 1.0)
HANGAR_RGBA = Rgba(0.62, 0.64, 0.66, 1.0)
# A ship's hangar face stands this far beyond the cue's plane (the board, 3 cm in front of
# its backing, is mounted on it).
HANGAR_BEHIND_CUE_M = 0.1
LABEL_PLATFORM, LABEL_PAD, LABEL_CUE = 2, 3, 4
PAD_THICKNESS_M = 0.004


class PlatformGeometry(FramePoseSource):
    """Registers the vehicle (a deck on a body, or a ship's flight deck on its hull with a
    hangar forward) and the 3 x 3 ft pad with SceneGraph on the frame P (pad centre on the
    pad surface), the cue board on its own frame Q (on the deck, or on its stabilised
    mount: cue.stabilized), and poses both.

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
                 occlusion_fraction: float = 0.0, distractor: bool = False):
        super().__init__(scene_graph, "platform", "platform", "platform_state",
                         PLATFORM_STATE_SIZE)
        self._cue = cue
        self._cue_frame_id = scene_graph.RegisterFrame(self._source_id, GeometryFrame("cue"))
        self._register(scene_graph, platform, cue)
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
        if platform.kind == "ship" and platform.show_vehicle:
            self._register_ship(sg, platform, cue)
        if platform.show_vehicle:
            add_visual(sg, src, frame, "pad", Box(platform.pad_size_m, platform.pad_size_m,
                                                  PAD_THICKNESS_M),
                       RigidTransform([0, 0, -PAD_THICKNESS_M / 2]), PAD_RGBA, label=LABEL_PAD)

        plugin = make_cue(cue)
        panel = plugin.panel_size_m
        for v in plugin.visuals():  # the board (and its backing) on the cue frame
            add_visual(sg, src, self._cue_frame_id, v.name, v.shape, v.X_QG, v.rgba,
                       label=LABEL_CUE)
        post_bottom = -height
        post_top = cue.height_m - panel / 2
        if post_top - post_bottom > 0.01:
            add_visual(sg, src, frame, "cue_post", Box(0.05, 0.05, post_top - post_bottom),
                       RigidTransform([cue.forward_offset_m + 0.07, 0,
                                       (post_top + post_bottom) / 2]),
                       POST_RGBA, label=LABEL_PLATFORM)

    def _register_ship(self, sg, platform: PlatformConfig, cue: CueConfig) -> None:
        """The hull (from the flight deck's underside to 0.3 m below the water, centred on
        the centre of motion) and a hangar from just beyond the cue to the bow's half."""
        src, frame = self._source_id, self._frame_id
        deck_bottom = -PAD_THICKNESS_M - min(0.05, platform.deck_height_m)
        draft = 0.3
        hull_height = platform.deck_height_m + deck_bottom + draft
        centre_x = platform.pad_aft_m
        add_visual(sg, src, frame, "hull",
                   Box(platform.ship_length_m, platform.ship_beam_m, hull_height),
                   RigidTransform([centre_x, 0, deck_bottom - hull_height / 2]), HULL_RGBA,
                   label=LABEL_PLATFORM)
        hangar_rear = cue.forward_offset_m + HANGAR_BEHIND_CUE_M
        hangar_front = centre_x + platform.ship_length_m / 4
        if hangar_front > hangar_rear:
            height = cue.height_m + 3 * cue.square_m + 0.3
            add_visual(sg, src, frame, "hangar",
                       Box(hangar_front - hangar_rear, 0.9 * platform.ship_beam_m, height),
                       RigidTransform([(hangar_front + hangar_rear) / 2, 0,
                                       deck_bottom + height / 2]), HANGAR_RGBA,
                       label=LABEL_PLATFORM)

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
