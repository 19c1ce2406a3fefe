"""Cues: what the UAV looks at. Each cue is a plug-in (:class:`Cue`): its model points in
the cue frame Q, its detector (the points in an image), its visuals (shapes on Q) and its
sizes, picked by ``cue.kind`` with :func:`make_cue`.

- ``checkerboard``: the paper's checkerboard of any size; its corners are found by
  ``corner_detection`` (OpenCV's chessboard detector, crop tracking, fixed order, the
  whole-board checks against other boards and wrong grids).
- ``aruco_board``: 2 x 2 ArUco markers; ``green_bar``: the paper's first cue.
- ``model``: the board's geometry in the platform frame, its texture, the relative pose.
- ``settings``: ``cue`` (:class:`CueConfig`).

No Drake systems: the world block draws a cue, the cue pose estimator finds it.

May import: drake_landing.vehicle, drake_landing.common.
"""

from drake_landing.cues.base import Cue, Visual, frame_for
from drake_landing.cues.registry import CUES, make_cue

__all__ = ["CUES", "Cue", "Visual", "frame_for", "make_cue"]
