"""The render window: only the pixels around the tracked cue, equal to the full frame's."""

import math

import cv2
import numpy as np
import pytest

from drake_landing.camera.window_camera import WindowedCamera, density_divisor, render_window
from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.cue_pose.estimator import measure_frame
from drake_landing.cues import corner_detection
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.diagram import build_landing_diagram, make_simulator
from drake_landing.studies.vision import CueRenderer


def test_window_holds_the_grown_box_and_the_principal_point():
    # Inner corners 40 px apart (2 squares = 40 px): 4 squares of margin = 80 px (+4).
    box = np.array([1.0, 900.0, 200.0, 940.0, 240.0, 0.0])
    x0, y0, x1, y1 = render_window(box, 1280, 720, 640.0, 360.0, 4.0)
    assert (x0, y0) == (math.floor(min(900 - 84, 639)), 116)
    assert (x1, y1) == (1024, 361)  # the optical axis (360) and a pixel below it
    assert x0 < 640 < x1 and y0 < 360 < y1
    # Supersampled render: the same window in render pixels, edges on whole blocks.
    w2 = render_window(box, 1280, 720, 1280.0, 720.0, 4.0, factor=2)
    assert w2 == tuple(2 * v for v in (x0, y0, x1, y1))
    # No box (cue not found last frame), or a non-finite one: the whole frame.
    assert render_window(np.zeros(6), 1280, 720, 640.0, 360.0, 4.0) == (0, 0, 1280, 720)
    bad = box.copy()
    bad[2] = np.nan
    assert render_window(bad, 1280, 720, 640.0, 360.0, 4.0) == (0, 0, 1280, 720)
    # A box near the image edge is clipped to the image.
    edge = np.array([1.0, 5.0, 5.0, 45.0, 45.0, 0.0])
    assert render_window(edge, 1280, 720, 640.0, 360.0, 4.0)[:2] == (0, 0)


def test_margin_smaller_than_the_detector_crop_is_rejected():
    with pytest.raises(ConfigError, match="camera.render_window_margin_squares"):
        load_scenario(None, ["camera.render_window_margin_squares: 2.0"])


@pytest.fixture(scope="module")
def renderer():
    # Pixel for pixel: one ray a pixel and no sensor noise (the noise of a window is drawn
    # for the window alone); the realistic look's density is tested below.
    return CueRenderer(overrides=["camera.width: 1280", "camera.height: 720",
                                  "camera.render_window: true", "camera.realism: ideal"])


POSES = [(1.5, 0.1, -0.3, 0.1), (2.5, -0.3, -0.4, -0.2), (4.0, 0.5, 0.2, 0.25),
         (6.0, -0.6, -0.5, 0.1), (8.0, 0.8, 0.3, -0.15), (10.0, -1.0, -0.6, 0.2),
         (12.0, 0.9, 0.1, -0.1)]


@pytest.mark.parametrize("pose", POSES)
def test_window_pixels_and_estimates_equal_the_full_frame(renderer, pose):
    """At 1.5-12 m the window (the cue's box grown by 4 squares, around the board whole)
    holds the full frame's pixels within 1 grey level, but for at most one pixel a frame
    (VTK's texture interpolation differs by a few levels there), and the estimator's pose
    from the windowed frame equals the full frame's within 1 mm (with the yaw prior it
    flies with; without it the side at 10 m, ill-conditioned, moved up to 5 mm)."""
    setup = renderer.setup
    grey_full, truth = renderer.render(*pose)
    detection = corner_detection.detect_corners(grey_full, None, setup.detector)
    assert detection is not None
    box = corner_detection.corner_box(detection.corners)
    camera = renderer.landing.windowed_camera
    context = camera.GetMyContextFromRoot(renderer.context)
    camera.cue_box_input_port().FixValue(context, np.r_[1.0, box, 0.0])
    grey_window = cv2.cvtColor(np.asarray(camera.color_image_output_port().Eval(context).data),
                               cv2.COLOR_RGBA2GRAY)
    x0, y0, x1, y1 = (int(v) for v in camera.render_window_output_port().Eval(context))
    assert (x1 - x0) * (y1 - y0) < 0.7 * 1280 * 720
    diff = np.abs(grey_window[y0:y1, x0:x1].astype(int) - grey_full[y0:y1, x0:x1])
    assert np.count_nonzero(diff > 1) <= 1 and diff.max() <= 8
    prior = (truth[3], setup.yaw_prior_sigma_rad)
    full, _ = measure_frame(setup, grey_full, None, box, prior)
    windowed, _ = measure_frame(setup, grey_window, None, box, prior)
    assert full is not None and windowed is not None
    np.testing.assert_allclose(windowed.as_array()[:3], full.as_array()[:3], atol=1e-3)
    assert windowed.yaw == pytest.approx(full.yaw, abs=math.radians(0.05))
    # And both are the cue's pose (the 720p accuracy of the vision validation).
    assert abs(full.fwd - truth[0]) < 0.02 * truth[0]


def test_a_lost_cue_is_rendered_at_one_ray_a_pixel():
    """While the cue is lost a supersampled camera renders a quarter of the rays (the
    search's whole frame); a tracked window every ray."""
    tracked = np.array([1.0, 500.0, 200.0, 600.0, 300.0, 0.0])
    lost = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 3.0])
    assert density_divisor(tracked, 2) == 1
    assert density_divisor(lost, 2) == 2
    assert density_divisor(lost, 2, supersample_while_lost=True) == 1
    assert density_divisor(lost, 1) == 1  # unsupersampled: one ray a pixel already


@pytest.mark.slow
def test_the_lost_frame_finds_the_board_where_every_ray_does():
    """The lost frame's coarse render (interpolated up) and every ray's give the board's
    corners within a pixel (measured 0.6 px at 12 m: a ray a pixel snaps edges to the
    pixels), the box the next frame's window is built on at every ray."""
    renderer = CueRenderer(overrides=["camera.width: 1280", "camera.height: 720",
                                      "camera.render_window: true",
                                      "camera.realism: realistic"])
    setup = renderer.setup
    camera = renderer.landing.windowed_camera
    context = camera.GetMyContextFromRoot(renderer.context)
    for pose in [(2.0, -0.2, -0.4, -0.15), (6.0, 0.5, 0.2, 0.2), (12.0, -0.8, 0.1, -0.1)]:
        grey_every, _ = renderer.render(*pose)  # the RgbdSensor's frame: every ray
        camera.cue_box_input_port().FixValue(context, np.r_[np.zeros(5), 1.0])
        assert camera.render_divisor_output_port().Eval(context)[0] == 2
        image = renderer.landing.diagram.GetOutputPort("estimator_image").Eval(renderer.context)
        grey_lost = cv2.cvtColor(np.asarray(image.data), cv2.COLOR_RGBA2GRAY)
        a = corner_detection.detect_corners(grey_lost, None, setup.detector)
        b = corner_detection.detect_corners(grey_every, None, setup.detector)
        assert a is not None and b is not None
        assert np.abs(a.corners - b.corners).max() < 1.0


@pytest.mark.slow
def test_windowed_landing_renders_a_fraction_of_the_pixels(monkeypatch):
    """A rendered landing with the render window lands within its threshold, rendering the
    whole frame only until the cue is first found, and under half of it on average then
    (rays: the supersampled frame's, each at its density)."""
    areas, divisors = [], []
    calc = WindowedCamera._calc_image

    def counted(self, context, output):
        x0, y0, x1, y1 = self.window(context)
        divisors.append(self.divisor(context))
        areas.append((x1 - x0) * (y1 - y0) / (self._info.width() * self._info.height()))
        calc(self, context, output)

    monkeypatch.setattr(WindowedCamera, "_calc_image", counted)
    scenario = load_scenario(paths.scenario_path("straight_2mps"),
                             ["camera.render_window: true", "seed: 0"])
    assert scenario.camera.supersample == 2  # the default, realistic camera
    landing = build_landing_diagram(scenario)
    simulator = make_simulator(landing, scenario)
    simulator.AdvanceTo(scenario.duration_s)
    context = simulator.get_context()
    touchdown = landing.monitor.evaluate(landing.monitor.GetMyContextFromRoot(context))
    assert touchdown.landed
    frames = context.get_time() / scenario.outer_loop_period_s
    assert len(areas) == pytest.approx(frames, abs=2)  # one render a frame, no more
    # Whole frames at a quarter of the rays until the cue is first found (take-off),
    # windows at every ray from then on: 5-13 % of the frame beyond 5 m, growing to 91 % at
    # the 1.04 m the final approach comes to (measured; the board and its margin alone
    # fill 88 % at 1.1 m).
    first = next(i for i, a in enumerate(areas) if a < 1.0)
    assert first > 0 and all(d == 2 for d in divisors[:first])
    assert all(d == 1 for d in divisors[first:]) and all(a < 0.92 for a in areas[first:])
    assert np.mean(areas[first:]) < 0.5
