"""The Meshcat replay opens on the landing and follows it: replay.html screenshotted in a
real browser (headless Chromium) finds the UAV and the cue at the start and at the end."""

import shutil
import subprocess
import time

import cv2
import numpy as np
import pytest

from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.replay import ChaseCamera, followed_point, initial_camera
from drake_landing.sim.run import run_landing

CHROMIUM = next((shutil.which(name) for name in ("chromium", "chromium-browser",
                                                 "google-chrome") if shutil.which(name)), None)
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="headless Chromium is not installed (Debian: apt-get install "
    "chromium), so the replay is not checked in a browser")


# The browser's window (px). Software WebGL's cost grows steeply with it (measured here: a
# replay page 3.5 s at 640 x 360, 16 s at 960 x 540, 35-50 s at 1280 x 720).
VIEW_PX = (640, 360)


def screenshot(html, at_ms: int, tmp_path) -> np.ndarray:
    """The page after at_ms of (virtual) time, VIEW_PX, as BGR. Chromium is stopped once
    it reports the file written: it then often lingers 15-30 s before exiting on its own."""
    png = tmp_path / f"shot_{html.stem}_{at_ms}.png"
    log_path = tmp_path / f"chromium_{html.stem}_{at_ms}.log"
    with log_path.open("w") as log:
        proc = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking",
             "--disable-component-update", "--disable-sync",
             f"--user-data-dir={tmp_path / f'profile_{html.stem}_{at_ms}'}",
             f"--window-size={VIEW_PX[0]},{VIEW_PX[1]}", f"--virtual-time-budget={at_ms}",
             f"--screenshot={png}", html.as_uri()],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=log)
        deadline = time.monotonic() + 180
        while proc.poll() is None and time.monotonic() < deadline:
            if "bytes written to file" in log_path.read_text(errors="replace"):
                break
            time.sleep(0.1)
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    assert png.is_file(), log_path.read_text(errors="replace")[-2000:]
    return cv2.imread(str(png))


# Meshcat's animation shown at one frame, paused.
_SEEK = """<script type="text/javascript">
window.addEventListener("load", () => setTimeout(() => {
  viewer.animator.seek(%s); viewer.animator.pause(); viewer.set_dirty();
}, 0));
</script>
"""

# Virtual time (ms) given to a paused page, longer each time the cue is not yet drawn: its
# texture decodes outside Chromium's virtual clock, so under load it can lag the geometry.
BUDGETS_MS = (500, 2000, 8000)


def find_uav(image: np.ndarray):
    """The UAV's magenta body (vehicle.geometry.BODY_RGBA): its centre (px), or None."""
    mask = cv2.inRange(cv2.cvtColor(image, cv2.COLOR_BGR2HSV), (145, 120, 60), (175, 255, 255))
    ys, xs = np.nonzero(mask)
    return (xs.mean(), ys.mean()) if len(xs) >= 8 else None


def find_cue(image: np.ndarray):
    """The checkerboard's inner corners (OpenCV's detector): their centre (px), or None."""
    # Searched at 1280 px wide: the cue's 25 px in a 640 px view are too few for OpenCV.
    zoom = 1280 / image.shape[1]
    grey = cv2.resize(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY), None, fx=zoom, fy=zoom,
                      interpolation=cv2.INTER_CUBIC)
    ok, corners = cv2.findChessboardCorners(
        grey, (3, 3), cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
    return corners.reshape(-1, 2).mean(axis=0) / zoom if ok else None


def paused_at(text: str, time_s: float) -> str:
    """The page with the animation sought to time_s (and paused) once loaded. Seeking to
    the end shows the last frame at once, where playing to it in a software renderer took
    minutes of virtual time; the chase moves the view by the landing's displacement since
    the frame before, so it ends where playing it through would."""
    end = text.rindex("</body>")
    return text[:end] + _SEEK % repr(time_s) + text[end:]


def uav_and_cue(page, tmp_path):
    """The UAV's and the cue's centres (px) in the paused page, once both are drawn."""
    for at_ms in BUDGETS_MS:
        image = screenshot(page, at_ms, tmp_path)
        uav, cue = find_uav(image), find_cue(image)
        if uav is not None and cue is not None:
            break
    return uav, cue


@needs_chromium
@pytest.mark.parametrize("name", ["straight_0.5mps", "straight_8.5mps"])
@pytest.mark.slow
def test_the_replay_opens_on_the_landing_and_follows_it(name, tmp_path):
    scenario = load_scenario(paths.scenario_path(name), ["camera.kind: keypoints"])
    result = run_landing(scenario, tmp_path / "run", html=True, figures=False, quiet=True)
    assert result["landed"]
    text = (tmp_path / "run" / "replay.html").read_text()
    at_start, at_end = tmp_path / "at_start.html", tmp_path / "at_end.html"
    at_start.write_text(paused_at(text, 0.0))
    at_end.write_text(paused_at(text, 1e9))
    for page in (at_start, at_end):
        uav, cue = uav_and_cue(page, tmp_path)
        assert uav is not None and cue is not None, (name, page.name, uav, cue)
        if page == at_end:  # landed: the UAV on the pad, just before the cue
            # within 200 px of a 1280 px view
            assert np.hypot(uav[0] - cue[0], uav[1] - cue[1]) < VIEW_PX[0] / 6.4, (uav, cue)
    if name == "straight_8.5mps":
        # Without the chase, a fast landing leaves the first frame's view: the check above
        # is not true of any page.
        start = text.index("<script type=\"text/javascript\">\n// drake_landing")
        text = text[:start] + text[text.index("</script>", start) + 9:]
        still = tmp_path / "still.html"
        still.write_text(paused_at(text, 1e9))
        image = screenshot(still, 1000, tmp_path)
        # The UAV has left the view (the platform, far off, may still show its cue).
        assert find_uav(image) is None, find_cue(image)


class _Recorder:
    """Stands in for Meshcat in the live chase: records the camera poses it is sent."""

    def __init__(self):
        self.poses = []

    def GetTrackedCameraPose(self):
        return None  # no browser with ?tracked_camera=on

    def SetCameraPose(self, camera, target):
        self.poses.append((np.array(camera), np.array(target)))


def test_the_live_view_follows_the_midpoint_of_the_uav_and_the_cue():
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    scenario = load_scenario(None, ["camera.kind: keypoints"])
    recorder = _Recorder()
    builder = DiagramBuilder()
    chase = builder.AddSystem(ChaseCamera(recorder, scenario.cue, 0.1))
    uav = np.zeros(12)
    uav[:3] = [-3.0, 1.5, 1.0]
    platform = [np.zeros(12), np.zeros(12)]
    platform[1][0] = 2.0  # the platform 2 m further on
    uav_source = builder.AddSystem(ConstantVectorSource(uav))
    platform_source = builder.AddSystem(ConstantVectorSource(platform[0]))
    builder.Connect(uav_source.get_output_port(), chase.uav_state_input_port())
    builder.Connect(platform_source.get_output_port(), chase.platform_state_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.05)
    camera0, target0 = recorder.poses[0]
    np.testing.assert_allclose((camera0, target0),
                               initial_camera(uav, platform[0], scenario.cue))
    source_context = platform_source.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    platform_source.get_mutable_source_value(source_context).set_value(platform[1])
    simulator.AdvanceTo(0.15)
    camera1, target1 = recorder.poses[-1]
    np.testing.assert_allclose(target1, followed_point(uav, platform[1], scenario.cue))
    np.testing.assert_allclose(camera1 - camera0, target1 - target0)  # moved with it
    np.testing.assert_allclose(target1 - target0, [1.0, 0.0, 0.0], atol=1e-12)
