"""The camera's optics and pixels (drake_landing.camera.sensor) and camera.realism."""

import math

import numpy as np
import pytest

from drake_landing.camera.sensor import CameraSensor, SensorParams, expose, noise_sigma_dn
from drake_landing.camera.settings import CameraConfig
from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario

SMALL_PIXELS = SensorParams(blur_sigma_px=0.0, full_well_e=5000.0, read_noise_e=3.0)


@pytest.mark.parametrize("level", [30, 128, 220])
def test_noise_is_the_photon_transfer_curves(level):
    """Shot noise grows with the square root of the light: 5000 electrons at full well give
    2.56 grey levels at mid-grey, 1.24 at 30, 3.36 at 220 (read noise adds 0.15); the mean
    stays (no bias from the rounding)."""
    image = np.full((400, 400, 3), level, np.uint8)
    out = expose(image, SMALL_PIXELS, np.random.default_rng(0)).astype(float)
    expected = math.sqrt(level * 255 / 5000 + (3 * 255 / 5000) ** 2)
    assert float(noise_sigma_dn(level, SMALL_PIXELS)) == pytest.approx(expected)
    assert np.std(out) == pytest.approx(math.sqrt(expected**2 + 1 / 12), rel=0.03)
    assert np.mean(out) == pytest.approx(level, abs=0.02)


def test_the_lens_blurs_an_edge_by_its_point_spread_function():
    """A sharp edge through a Gaussian PSF of sigma 0.5 px: its 10-90 % rise spans 2.56
    sigma (1.28 px), and its half-way level stays on the edge."""
    x = np.arange(64)
    edge = np.where(x < 32, 20, 220).astype(np.uint8)
    image = np.repeat(np.repeat(edge[None, :, None], 8, axis=0), 3, axis=2)
    upsampled = np.repeat(image, 16, axis=1)  # 16 samples a pixel, so the rise is resolved
    out = expose(upsampled, SensorParams(blur_sigma_px=0.5 * 16), np.random.default_rng(0))
    profile = out[4, :, 0].astype(float)
    level = (profile - 20) / 200
    rise = (np.argmax(level > 0.9) - np.argmax(level > 0.1)) / 16
    assert rise == pytest.approx(2.563 * 0.5, abs=0.1)
    assert np.argmax(level >= 0.5) / 16 == pytest.approx(32, abs=1 / 16 + 1e-9)


def test_the_sensor_system_is_seeded_by_frame_and_exposes_only_the_window():
    from pydrake.systems.sensors import ImageRgba8U
    sensor = CameraSensor(SMALL_PIXELS, seed=3, period_s=0.1, width=64, height=48)
    context = sensor.CreateDefaultContext()
    image = ImageRgba8U(64, 48)
    image.mutable_data[:] = 128
    sensor.image_in_input_port().FixValue(context, image)

    def frame_at(t):
        context.SetTime(t)
        return np.asarray(sensor.image_out_output_port().Eval(context).data).copy()

    a, b, c = frame_at(0.3), frame_at(0.3), frame_at(0.4)
    np.testing.assert_array_equal(a, b)  # the same frame, the same noise
    assert np.any(a != c) and np.all(a[..., 3] == 128)  # alpha untouched
    sensor.render_window_input_port().FixValue(context, [10.0, 8.0, 30.0, 20.0])
    windowed = frame_at(0.3)
    inside = np.zeros((48, 64), bool)
    inside[7:21, 9:31] = True  # the window and the blur's reach (1 px)
    assert np.all(windowed[~inside][:, :3] == 128)
    assert np.std(windowed[8:20, 10:30, :3]) > 2


def test_realism_sets_the_look_where_the_scenario_does_not():
    default = load_scenario(None, []).camera  # realistic by default
    assert (default.realism, default.supersample, default.blur_sigma_px, default.full_well_e,
            default.read_noise_e) == ("realistic", 2, 0.5, 5000.0, 3.0)
    assert CameraConfig() == default  # the dataclass's defaults are the preset's
    ideal = load_scenario(None, ["camera.realism: ideal"]).camera
    assert (ideal.supersample, ideal.blur_sigma_px, ideal.full_well_e, ideal.read_noise_e) == \
        (1, 0.0, 0.0, 0.0)
    real = load_scenario(None, ["camera.realism: realistic"]).camera
    assert (real.supersample, real.blur_sigma_px, real.full_well_e, real.read_noise_e) == \
        (2, 0.5, 5000.0, 3.0)
    kept = load_scenario(None, ["camera.supersample: 2", "camera.realism: ideal"]).camera
    assert kept.supersample == 2 and kept.full_well_e == 0.0
    mixed = load_scenario(None, ["camera.supersample: 3", "camera.realism: realistic"]).camera
    assert mixed.supersample == 3 and mixed.full_well_e == 5000.0
    with pytest.raises(ConfigError, match="camera.realism"):
        load_scenario(None, ["camera.realism: photoreal"])
    with pytest.raises(ConfigError, match="camera.full_well_e"):
        load_scenario(None, ["camera.full_well_e: 10"])


@pytest.mark.slow
def test_the_realistic_camera_is_as_accurate_as_the_ideal_one_at_3_m():
    """Averaged pixels, the lens's blur and the photon noise together: the pose at 3 m is
    within 1 cm forward and 3 cm sideways of the truth, frame after frame of fresh noise."""
    from drake_landing.studies.vision import CueRenderer
    renderer = CueRenderer(overrides=["camera.realism: realistic",
                                      "camera.render_window: false"])
    from drake_landing.cue_pose.estimator import measure_frame
    errors = []
    for k, pose in enumerate([(3.0, 0.3, 0.1, 0.1), (3.0, -0.4, -0.2, -0.15),
                              (3.0, 0.0, 0.2, 0.25)]):
        renderer.context.SetTime(0.1 * k)
        grey, truth = renderer.render(*pose)
        estimate, _ = measure_frame(renderer.setup, grey, None, renderer.tracking_box(truth))
        assert estimate is not None
        errors.append(estimate.as_array() - truth)
    errors = np.abs(np.array(errors))
    assert errors[:, 0].max() < 0.01 and errors[:, 1].max() < 0.03 and errors[:, 2].max() < 0.01


def test_the_realistic_ground_is_textured():
    """Under camera.realism: realistic the ground below the horizon has texture (grey levels
    varying by more than 5 without any sensor noise); the ideal ground is one flat colour."""
    from drake_landing.studies.vision import CueRenderer
    spread = {}
    for realism in ("ideal", "realistic"):
        renderer = CueRenderer(overrides=[
            f"camera.realism: {realism}", "camera.width: 320", "camera.height: 180",
            "camera.full_well_e: 0", "camera.blur_sigma_px: 0", "camera.render_window: false"])
        grey, _ = renderer.render(3.0, 0.0, 0.2, 0.0)
        spread[realism] = float(np.std(grey[150:, :60]))  # ground, beside the cue's post
    assert spread["ideal"] == 0.0 and spread["realistic"] > 5.0, spread
