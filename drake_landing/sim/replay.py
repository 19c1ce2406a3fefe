"""The Meshcat view framed on the landing: it opens on the UAV, the pad and the cue, and
follows the approach.

- At the start, :func:`initial_camera` places Meshcat's camera behind and beside the
  platform, above it, looking at the midpoint of the UAV and the cue.
- Live (``simulate --meshcat``), :class:`ChaseCamera` moves the view target with that
  midpoint every outer-loop tick and the camera by the same displacement (with
  ``?tracked_camera=on`` in the URL, from wherever the user has orbited it to).
- In the replay (``simulate --html``), :func:`record_touchdown` adds the touchdown phase
  (its feet on the deck, flown in the contact model after the diagram stops) to the
  recording, and :func:`add_chase_view` adds the same chase to
  Drake's self-contained page as a few lines of script run in the browser at every
  frame: the recording holds the objects' motion, the script keeps them in view, and the
  user can still orbit and zoom.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_landing.cues.settings import CueConfig
from drake_landing.vehicle.dynamics import STATE_SIZE
from drake_landing.world.platform_path import PLATFORM_STATE_SIZE, YAW
from drake_landing.world.platform_trajectory import X_WQ_from_state

# Meshcat paths of the frames the view follows: MeshcatVisualizer's prefix, then the
# SceneGraph frame names (drake_landing.vehicle.geometry, drake_landing.world.platform_geometry).
FOLLOWED_PATHS = ("/drake/visualizer/uav_body", "/drake/visualizer/cue")
# Where the camera sits from the followed point, in the platform's heading frame at the
# start (behind, to the right, above): the UAV's start, the pad and the cue fit in the view.
CAMERA_OFFSET_P = np.array([-3.5, -3.5, 2.5])


def followed_point(uav_state, platform_state, cue: CueConfig) -> np.ndarray:
    """The midpoint of the UAV and the cue (world, m)."""
    p_WQ = X_WQ_from_state(platform_state, cue).translation()
    return (np.asarray(uav_state[:3], float) + p_WQ) / 2


def initial_camera(uav_state, platform_state, cue: CueConfig) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, view target), world, for the first frame."""
    target = followed_point(uav_state, platform_state, cue)
    c, s = math.cos(platform_state[YAW]), math.sin(platform_state[YAW])
    R_WP = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return target + R_WP @ CAMERA_OFFSET_P, target


class ChaseCamera(LeafSystem):
    """Keeps a live Meshcat view on the landing: every period the view target moves to the
    midpoint of the UAV and the cue, and the camera with it.

    .. pydrake_system::

        name: ChaseCamera
        input_ports:
        - uav_state
        - platform_state

    - ``uav_state`` (12): the plant's state.
    - ``platform_state`` (12): the platform trajectory's output.
    """

    def __init__(self, meshcat, cue: CueConfig, period_s: float):
        super().__init__()
        self._meshcat, self._cue = meshcat, cue
        self._uav = self.DeclareVectorInputPort("uav_state", STATE_SIZE)
        self._platform = self.DeclareVectorInputPort("platform_state", PLATFORM_STATE_SIZE)
        self._camera: np.ndarray | None = None
        self._target: np.ndarray | None = None
        self.DeclarePeriodicPublishEvent(period_s, 0.0, self._publish)

    def uav_state_input_port(self):
        return self._uav

    def platform_state_input_port(self):
        return self._platform

    def _publish(self, context) -> None:
        uav = self._uav.Eval(context)
        platform = self._platform.Eval(context)
        target = followed_point(uav, platform, self._cue)
        if self._target is None:
            camera, target = initial_camera(uav, platform, self._cue)
        else:
            tracked = self._meshcat.GetTrackedCameraPose()  # where the user orbited to
            camera = (tracked.translation() if tracked is not None else self._camera)
            camera = camera + (target - self._target)
        self._meshcat.SetCameraPose(camera, target)
        self._camera, self._target = camera, target


def record_touchdown(landing, root_context, record, frame_period_s: float) -> int:
    """Adds the touchdown phase to the visualizer's recording, one frame every
    frame_period_s (Meshcat's frame rate): the UAV at its contact-model state, interpolated
    between the phase's steps, and the platform at its pose at the frame's time (it changes
    root_context's time and UAV state). Returns the frames added."""
    visualizer = landing.visualizer
    context = visualizer.GetMyContextFromRoot(root_context)
    times = record.t_first_contact_s + record.times_s
    if len(times) == 0:
        return 0
    frames = np.arange(times[0], times[-1] + 1e-9, frame_period_s)
    states = np.column_stack([np.interp(frames, times, column)
                              for column in np.asarray(record.uav_states).T])
    for t, x in zip(frames, states):
        root_context.SetTime(float(t))
        landing.set_uav_state(root_context, x)
        visualizer.ForcedPublish(context)
    return len(frames)


# The replay's chase, run by the browser on Drake's page (its global `viewer` is meshcat's
# Viewer; scene positions are three.js's y-up world, as are the camera and its target).
_CHASE_SCRIPT = """
<script type="text/javascript">
// drake_landing: keep the landing in view. Every frame the view target moves to the
// midpoint of the UAV and the cue, and the camera and the lights move with it; orbit and
// zoom still work.
(function () {
  const paths = %(paths)s;
  let last = null;
  function centre() {
    let x = 0, y = 0, z = 0, n = 0;
    for (const path of paths) {
      const node = viewer.scene_tree.find(path);
      if (!node || !node.object) continue;
      node.object.updateMatrixWorld(true);
      const e = node.object.matrixWorld.elements;
      x += e[12]; y += e[13]; z += e[14]; n += 1;
    }
    return n === paths.length ? [x / n, y / n, z / n] : null;
  }
  function follow() {
    const c = centre();
    if (c !== null) {
      if (last !== null) {
        const d = [c[0] - last[0], c[1] - last[1], c[2] - last[2]];
        for (const moved of [viewer.camera, viewer.scene_tree.find(["Lights"]).object]) {
          moved.position.set(moved.position.x + d[0], moved.position.y + d[1],
                             moved.position.z + d[2]);
        }
        viewer.controls.target.set(c[0], c[1], c[2]);
        viewer.set_dirty();
      }
      last = c;
    }
    requestAnimationFrame(follow);
  }
  requestAnimationFrame(follow);
})();
</script>
"""


def add_chase_view(html: str, paths=FOLLOWED_PATHS) -> str:
    """Drake's StaticHtml page with the chase view's script added before ``</body>``."""
    segments = [[part for part in path.split("/") if part] for path in paths]
    script = _CHASE_SCRIPT % {"paths": repr(segments).replace("'", '"')}
    head, sep, tail = html.rpartition("</body>")
    if not sep:
        raise ValueError("not a Meshcat page: no </body>")
    return head + script + sep + tail
