"""The platform as a Drake model: ``models/ground_vehicle.sdf`` or ``models/ship.sdf``, its
parts sized to a scenario (:func:`platform_model_text`). The same text gives the scene's
geometry (:class:`~drake_landing.world.platform_geometry.PlatformGeometry`: the rendered
camera and Meshcat) and the touchdown's contact (``drake_landing.touchdown.model``)."""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET

from drake_landing.common import paths
from drake_landing.common.geometry_util import add_model_text
from drake_landing.cues.settings import CueConfig
from drake_landing.world.settings import PlatformConfig, deck_x_range_m

PLATFORM_BODY = "deck"  # the link whose frame is P, the pad's centre on its top face
PAD_THICKNESS_M = 0.004
DECK_THICKNESS_M = 0.05  # at most; a lower deck is as thick as it is high
SHIP_DRAFT_M = 0.3  # the hull's depth below the water
BODY_CLEARANCE_M = 0.25  # under a ground vehicle's body
# A ship's hangar face stands this far beyond the cue's plane (the board, 3 cm in front of
# its backing, is mounted on it).
HANGAR_BEHIND_CUE_M = 0.1


def model_file(platform: PlatformConfig) -> str:
    return "ship.sdf" if platform.kind == "ship" else "ground_vehicle.sdf"


def platform_parts(platform: PlatformConfig, cue: CueConfig,
                   cue_panel_m: float) -> dict[str, tuple[tuple, tuple]]:
    """Each part the platform has: name -> (box size, box centre in P), m."""
    _, deck_front = deck_x_range_m(platform)
    length, width, height = (platform.vehicle_length_m, platform.vehicle_width_m,
                             platform.deck_height_m)
    parts = {"pad": ((platform.pad_size_m, platform.pad_size_m, PAD_THICKNESS_M),
                     (0.0, 0.0, -PAD_THICKNESS_M / 2))}
    deck_top = -PAD_THICKNESS_M
    deck_thickness = min(DECK_THICKNESS_M, height)
    deck_bottom = deck_top - deck_thickness
    if height > 0:
        parts["deck"] = ((length, width, deck_thickness),
                         (deck_front - length / 2, 0.0, deck_top - deck_thickness / 2))
        body_height = height - deck_thickness - BODY_CLEARANCE_M
        if platform.kind != "ship" and body_height > 0.05:  # a body, with ground clearance
            parts["body"] = ((length, width * 0.95, body_height),
                             (deck_front - length / 2, 0.0, deck_bottom - body_height / 2))
    if platform.kind == "ship":
        parts.update(_ship_parts(platform, cue, deck_bottom))
    post_bottom, post_top = -height, cue.height_m - cue_panel_m / 2
    if post_top - post_bottom > 0.01:
        parts["cue_post"] = ((0.05, 0.05, post_top - post_bottom),
                             (cue.forward_offset_m + 0.07, 0.0, (post_top + post_bottom) / 2))
    return parts


def contact_parts(platform: PlatformConfig, cue: CueConfig,
                  cue_panel_m: float) -> dict[str, tuple[tuple, tuple]]:
    """The collision boxes the feet touch: name -> (box size, box centre in P), m. The pad
    with the deck under it as one box (a foot's compression, up to a centimetre, must not
    reach a thin box's far face, where point contact's normal flips), the deck around the
    pad in four strips (the pad's footprint left out: a foot on the pad touches it once),
    and a ship's hull."""
    visual = platform_parts(platform, cue, cue_panel_m)
    (pad, _, pad_thickness), _ = visual["pad"]
    depth = pad_thickness + DECK_THICKNESS_M
    parts = {"pad": ((pad, pad, depth), (0.0, 0.0, -depth / 2))}
    if "deck" in visual:
        (length, width, thickness), (cx, _, cz) = visual["deck"]
        x0, x1, y1, half = cx - length / 2, cx + length / 2, width / 2, pad / 2
        strips = {"deck_rear": ((x0, min(-half, x1)), (-y1, y1)),
                  "deck_front": ((max(half, x0), x1), (-y1, y1)),
                  "deck_left": ((max(-half, x0), min(half, x1)), (half, y1)),
                  "deck_right": ((max(-half, x0), min(half, x1)), (-y1, -half))}
        for name, ((xa, xb), (ya, yb)) in strips.items():
            if xb - xa > 1e-9 and yb - ya > 1e-9:
                parts[name] = ((xb - xa, yb - ya, thickness), ((xa + xb) / 2, (ya + yb) / 2, cz))
    if "hull" in visual:
        parts["hull"] = visual["hull"]
    return parts


def _ship_parts(platform: PlatformConfig, cue: CueConfig, deck_bottom: float) -> dict:
    """The hull (from the flight deck's underside to SHIP_DRAFT_M below the water, centred
    on the centre of motion) and a hangar from just beyond the cue to the bow's half."""
    hull_height = platform.deck_height_m + deck_bottom + SHIP_DRAFT_M
    centre_x = platform.pad_aft_m
    parts = {"hull": ((platform.ship_length_m, platform.ship_beam_m, hull_height),
                      (centre_x, 0.0, deck_bottom - hull_height / 2))}
    hangar_rear = cue.forward_offset_m + HANGAR_BEHIND_CUE_M
    hangar_front = centre_x + platform.ship_length_m / 4
    if hangar_front > hangar_rear:
        height = cue.height_m + 3 * cue.square_m + 0.3
        parts["hangar"] = ((hangar_front - hangar_rear, 0.9 * platform.ship_beam_m, height),
                           ((hangar_front + hangar_rear) / 2, 0.0, deck_bottom + height / 2))
    return parts


def platform_model_text(platform: PlatformConfig, cue: CueConfig, cue_panel_m: float) -> str:
    """The platform's SDFormat with platform_parts' visuals and contact_parts' collision
    boxes; a part the scenario's platform has not (no body under a low deck, no hangar) is
    left out."""
    def frozen(parts: dict) -> tuple:
        return tuple(sorted((name, tuple(map(float, size)), tuple(map(float, centre)))
                            for name, (size, centre) in parts.items()))
    return _edited_model(model_file(platform), frozen(platform_parts(platform, cue, cue_panel_m)),
                         frozen(contact_parts(platform, cue, cue_panel_m)))


@functools.lru_cache(maxsize=16)  # a sweep's runs share their platform's text
def _edited_model(file_name: str, visuals: tuple, collisions: tuple) -> str:
    ET.register_namespace("drake", "http://drake.mit.edu")  # Drake reads "drake:" names
    root = ET.fromstring((paths.models_dir() / file_name).read_text())
    parts = {"visual": {name: rest for name, *rest in visuals},
             "collision": {name: rest for name, *rest in collisions}}
    for link in root.iter("link"):
        for element in list(link):
            if element.tag not in parts:
                continue
            part = parts[element.tag].get(element.get("name"))
            if part is None:
                link.remove(element)
                continue
            size, centre = part
            element.find("geometry/box/size").text = " ".join(map(repr, size))
            element.find("pose").text = " ".join(map(repr, centre)) + " 0 0 0"
    return ET.tostring(root, encoding="unicode")


def add_platform(plant, text: str, model_name: str = "platform"):
    """Parses a platform_model_text into plant (before Finalize); returns its body (P)."""
    return add_model_text(plant, text, model_name, PLATFORM_BODY)

