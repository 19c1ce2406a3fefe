"""What the UAV looks at under the scenario's ``guidance``: the cue and the camera on it for
each camera chain of the diagram, the primary first.

- ``vertical_cue``: the scenario's cue (the board beyond the pad) through its camera;
- ``pad_marker``: the AprilTag on the pad (:mod:`drake_landing.cues.pad_marker`) through
  the scenario's camera (pitched down, ``camera.pitch_deg``);
- ``fused``: both, the board through the camera and the marker through a second camera of
  the same kind pitched by ``guidance.pad_camera_pitch_deg``, mounted
  ``guidance.pad_camera_offset_forward_m`` ahead of the centre of mass.

The board stays on the vehicle whatever the guidance (the same platform for every variant).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from drake_landing.cues.settings import PAD_MARKER_KIND, CueConfig

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario


def pad_marker_cue(cue: CueConfig) -> CueConfig:
    """The pad marker's cue section: the board's frame and the marker's sizes, fixed to the
    deck (printed on the pad)."""
    return dataclasses.replace(cue, kind=PAD_MARKER_KIND, stabilized=False)


def views(s: Scenario) -> list[Scenario]:
    """One scenario per camera chain, with the cue and camera that chain reads (the primary
    first): the scenario itself for the vertical cue."""
    kind = s.guidance.kind
    if kind == "vertical_cue":
        return [s]
    pad = dataclasses.replace(s, cue=pad_marker_cue(s.cue))
    if kind == "pad_marker":
        return [pad]
    pad_camera = dataclasses.replace(s.camera, pitch_deg=s.guidance.pad_camera_pitch_deg,
                                     offset_forward_m=s.guidance.pad_camera_offset_forward_m)
    return [s, dataclasses.replace(pad, camera=pad_camera)]


def pad_marker(s: Scenario) -> CueConfig | None:
    """The pad marker's cue section when the guidance uses it, else None."""
    return pad_marker_cue(s.cue) if s.guidance.uses_pad_marker else None
