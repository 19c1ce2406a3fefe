"""The registered cue plug-ins, picked by ``cue.kind``."""

from __future__ import annotations

from drake_landing.cues.aruco_board import ArucoBoardCue
from drake_landing.cues.base import Cue
from drake_landing.cues.checkerboard import CheckerboardCue
from drake_landing.cues.green_bar import GreenBarCue
from drake_landing.cues.pad_marker import PadMarkerCue
from drake_landing.cues.settings import CueConfig

CUES: dict[str, type[Cue]] = {CheckerboardCue.kind: CheckerboardCue,
                              ArucoBoardCue.kind: ArucoBoardCue,
                              GreenBarCue.kind: GreenBarCue,
                              PadMarkerCue.kind: PadMarkerCue}


def make_cue(config: CueConfig) -> Cue:
    """The cue plug-in for a scenario's cue section (``cue.kind``)."""
    try:
        return CUES[config.kind](config)
    except KeyError:
        raise ValueError(f"unknown cue.kind {config.kind!r} (known: "
                         f"{', '.join(CUES)})") from None
