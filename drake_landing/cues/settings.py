"""The cue's settings (the scenario's ``cue``)."""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
from dataclasses import dataclass

from drake_landing.common.settings import require, require_positive

# The vertical cues a scenario's cue.kind names (drake_landing.cues.registry.CUES also has
# the pad marker, which guidance.kind selects).
CUE_KINDS = ("checkerboard", "aruco_board", "green_bar")
PAD_MARKER_KIND = "pad_marker"


@dataclass
class CueConfig:
    """The vertical board: by default the paper's checkerboard of 4 x 4 squares with a white
    margin of one square (so the panel is 6 squares wide), its plane forward_offset_m ahead
    of the pad centre and its centre height_m above the pad surface, facing the approaching
    UAV."""

    kind: str = "checkerboard"  # the plug-in: checkerboard | aruco_board | green_bar
    rows: int = 4  # checkerboard: squares down (3 or more)
    cols: int = 4  # checkerboard: squares across (3 or more)
    square_m: float = 0.12  # side of one square (the other cues are sized by it)
    forward_offset_m: float = 1.0  # the board's plane ahead of the pad centre
    height_m: float = 0.25  # the board's centre above the pad surface
    # On a gyro-stabilised mount (the horizon reference bar): the board's centre moves with
    # the deck, the board stays vertical and level. false: fixed to the deck, it rolls and
    # pitches with it (the same on a vehicle that does neither).
    stabilized: bool = True
    # Checkerboard: also the corners where its outer squares meet the white margin, each
    # side measured as a straight edge (drake_landing.cues.board_edges): twice the inner
    # corners' baseline, for yaw and side at range. false: the inner corners only (the
    # paper's).
    outer_corners: bool = True
    # The pad marker (guidance.kind pad_marker or fused): an AprilTag 36h11 of this side on
    # the pad centre (m), ...
    pad_marker_m: float = 0.6
    # ... and a small one of this side nested at its centre, for the last metre (m; 0:
    # none, a single tag; at most a fifth of the large one, to fit its central cells).
    pad_nested_marker_m: float = 0.12

    def validate(self, name: str = "cue") -> None:
        require(self.kind in CUE_KINDS, f"{name}.kind",
                f"must be one of {', '.join(CUE_KINDS)} (got {self.kind!r})")
        for key in ("rows", "cols"):
            v = getattr(self, key)
            require(isinstance(v, int) and v >= 3, f"{name}.{key}",
                    f"must be an integer of at least 3 squares (got {v})")
            require(v == 4 or self.kind == "checkerboard", f"{name}.{key}",
                    f"sizes only the checkerboard (cue.kind is {self.kind!r}; got {v})")
        require_positive(self.square_m, f"{name}.square_m")
        require_positive(self.pad_marker_m, f"{name}.pad_marker_m")
        require(0 <= self.pad_nested_marker_m <= self.pad_marker_m / 5 + 1e-12,
                f"{name}.pad_nested_marker_m",
                f"must be 0 (none) or at most a fifth of cue.pad_marker_m "
                f"({self.pad_marker_m / 5:g} m), to fit the large tag's central cells "
                f"(got {self.pad_nested_marker_m})")
