"""The checkerboard cue's geometry (pure; no rendering).

Cue frame Q: origin at the centre of the 3 x 3 inner-corner grid, Qx to the right and Qy
down as the approaching UAV sees the board, Qz into the board (the platform's forward
direction). A level camera facing the board head-on therefore has the same orientation as
Q (OpenCV's camera convention: x right, y down, z forward), and the paper's forward Z, side X
and vertical Y distances are the coordinates of the cue origin seen from the camera.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform

from drake_landing.common.frames import R_FLU_RDF
from drake_landing.cues.settings import CueConfig

SQUARES = 4  # Squares per side; the board has (SQUARES - 1)^2 = 9 inner corners.
MARGIN_SQUARES = 1  # White margin around the squares, in squares.
PANEL_SQUARES = SQUARES + 2 * MARGIN_SQUARES
TEXTURE_PX_PER_SQUARE = 100

# The cue frame Q (right-down-forward) in the platform frame P (forward-left-up).
R_PQ = R_FLU_RDF


def panel_size_m(cue: CueConfig) -> float:
    """Side of the cue's square panel (m): the squares (4 x 4, or the checkerboard's rows x
    cols: the larger) plus a one-square margin."""
    return (max(cue.rows, cue.cols) + 2 * MARGIN_SQUARES) * cue.square_m


def X_PQ(cue: CueConfig) -> RigidTransform:
    """Cue frame in the platform frame (pad centre on the pad surface)."""
    return RigidTransform(R_PQ, [cue.forward_offset_m, 0.0, cue.height_m])


def inner_corners_Q(cue: CueConfig) -> np.ndarray:
    """(9, 3) inner corners in Q, row by row from the top-left as the UAV sees the board."""
    nx, ny = cue.cols - 1, cue.rows - 1
    xs = (np.arange(nx) - (nx - 1) / 2) * cue.square_m
    ys = (np.arange(ny) - (ny - 1) / 2) * cue.square_m
    return np.array([[x, y, 0.0] for y in ys for x in xs])


def texture_image(squares: int = SQUARES) -> np.ndarray:
    """The panel's texture as an (H, W) uint8 image: squares x squares with a white margin
    of one square, the top-left square black (as seen from the front). squares = 5 is the
    fault layer's distractor board (models/distractor_checkerboard_5x5.png)."""
    px = TEXTURE_PX_PER_SQUARE
    panel = squares + 2 * MARGIN_SQUARES
    image = np.full((panel * px, panel * px), 255, np.uint8)
    for r in range(squares):
        for c in range(squares):
            if (r + c) % 2 == 0:
                r0, c0 = (r + MARGIN_SQUARES) * px, (c + MARGIN_SQUARES) * px
                image[r0:r0 + px, c0:c0 + px] = 0
    return image


DISTRACTOR_SQUARES = 5  # a 5 x 5 board: 16 inner corners, checkerboard-like but not the cue
# Where the distractor stands in the cue frame Q: beside the cue, to the UAV's left.
DISTRACTOR_OFFSET_Q = (-1.5, 0.0, 0.0)
OCCLUSION_OFFSET_M = 0.05  # the occluding bar stands this far in front of the board


def relative_pose(X_WC: RigidTransform, X_WQ: RigidTransform) -> np.ndarray:
    """Ground truth in the estimator's terms: [fwd, side, vert, yaw] of the cue origin from
    the camera C, in the cue frame Q (see drake_landing.cue_pose.pose). yaw is C's heading
    relative to Q about the down axis, positive to the right."""
    X_QC = X_WQ.inverse() @ X_WC
    p_QC = X_QC.translation()
    R = X_QC.rotation().matrix()
    yaw = float(np.arctan2(R[0, 2], R[2, 2]))
    return np.array([-p_QC[2], -p_QC[0], -p_QC[1], yaw])
