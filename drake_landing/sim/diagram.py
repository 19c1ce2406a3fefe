"""Assembles the landing scene into one Drake Diagram.

::

    PlatformTrajectory ─platform_state─► PlatformGeometry ─► SceneGraph ◄─ UavGeometry ◄─┐
                                                                │  ▲                     │
                                               query_object     │  └── GimbalFrame ◄─────┤
                                                                ▼                        │
                                     RgbdSensor (on the gimbal), or WindowedCamera      │
                                                           │ color_image (exported)      │
                                                      CuePoseEstimator (0.1 s)           │
                                                           │ cue_pose (exported)         │
                                       ┌───────────────────┴──────────┐                  │
                                 ScheduledPid (0.1 s) ─pid_command─► FlightModeSelector ◄┤
                                       ▲ applied_command                │ (0.1 s)        │
                                       └────────────── command ─────────┤ mode           │
                                                                        ▼                │
                                               Autopilot ──rotor_thrusts──► UavPlant ─state
                                                              LandingMonitor ◄─┘ (witness)

With ``camera.kind: keypoints`` a KeypointCamera (fed by the gimbal pose and the platform
state) replaces the renderer and RgbdSensor. With ``control: script`` the scenario's
open-loop ``commands`` (a zero-order hold of the listed steps) replace the PID and the mode
selector. With ``camera.render_window`` a WindowedCamera renders the estimator's frames (a
window around the cue while it is tracked, fed back from the estimator's ``cue_box``); the
RgbdSensor stays for the exported whole ``color_image``. With ``controller.deck_filter_s``
or ``heave_filter_s`` (a ship) the relative-state estimator models the deck's oscillation
and gives the controllers the cue's mean course (its ``deck_heave`` to the selector and the
PID). With a distorting ``camera.calibration`` the renderers draw the lens's pinhole
canvas and a LensDistortion (after any ImageDownsampler) gives the lens's image; with
``record_video`` a FrameRecorder writes the estimator's frames. With ``action_replaces`` (a
learning environment's diagram) the input port ``action`` takes the place of the PID's or
the selector's command, which becomes the output ``expert_command``.

``build_landing_diagram`` is a short sequence of one helper a block (``_add_world``,
``_add_uav``, ``_add_camera_chain``, ``_add_estimation``, ``_add_control``, ``_add_monitor``,
``_add_logs``, the MAVLink sender and ``_add_visualizer``), each returning a small dataclass
of the systems and ports it made for the next.

Size: the helpers of every block, read top to bottom in the order the diagram is built.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort, System
from pydrake.systems.primitives import (
    LogVectorOutput,
    PassThrough,
    TrajectorySource,
    VectorLogSink,
)
from pydrake.systems.sensors import RgbdSensor
from pydrake.trajectories import PiecewisePolynomial

from drake_landing.camera import faults as faults_lib
from drake_landing.camera import renderer as camera_lib
from drake_landing.camera.camera_faults import CameraFaults
from drake_landing.camera.frame_recorder import FrameRecorder
from drake_landing.camera.gimbal_frame import GimbalFrame
from drake_landing.camera.image_downsampler import ImageDownsampler
from drake_landing.camera.keypoint_camera import KeypointCamera
from drake_landing.camera.lens_distortion import LensDistortion
from drake_landing.camera.sensor import CameraSensor, SensorParams
from drake_landing.camera.window_camera import WindowedCamera
from drake_landing.control.flight_mode_selector import FlightModeSelector
from drake_landing.control.flight_modes import ModeParams
from drake_landing.control.scheduled_pid import PidSetup, ScheduledPid
from drake_landing.cue_pose.estimator import CuePoseEstimator, EstimatorSetup
from drake_landing.estimation.relative_state_estimator import (
    RelativeStateEstimator,
    RelativeStateSetup,
)
from drake_landing.flight.settings import resolve_inner_loop
from drake_landing.flight.uav_flight import FlightSetup, UavFlight
from drake_landing.monitor.landing_monitor import LandingMonitor, TouchdownGeometry
from drake_landing.scenario import guidance
from drake_landing.scenario.schema import Scenario
from drake_landing.sim.graphviz import graphviz_dot  # noqa: F401  (users import it here)
from drake_landing.sim.replay import ChaseCamera
from drake_landing.sim.simulator import (  # noqa: F401  (re-exported: users import them from here)
    initial_uav_state,
    make_simulator,
    reset_simulator,
    set_initial_conditions,
    set_run_seed,
)
from drake_landing.vehicle.dynamics import InnerLoop
from drake_landing.vehicle.geometry import UavGeometry
from drake_landing.vehicle.odometry import UavOdometry
from drake_landing.world.ground import add_ground
from drake_landing.world.platform_geometry import PlatformGeometry
from drake_landing.world.platform_trajectory import PlatformTrajectory
from drake_landing.world.sea_surface import SeaSurface
from drake_landing.world.wind import Wind, mean_airspeed, wind_active

if TYPE_CHECKING:
    from drake_landing.vehicle.autopilot import Autopilot
    from drake_landing.vehicle.plant import UavPlant


@dataclasses.dataclass
class LandingDiagram:
    """The built diagram and handles to its parts."""

    diagram: Diagram
    scene_graph: SceneGraph
    # The system whose ``state`` output is the UAV's and the one whose ``command`` input
    # flies it: UavPlant and Autopilot, or both the UavFlight (inner_loop compiled).
    plant: UavPlant | UavFlight
    autopilot: Autopilot | UavFlight
    platform: PlatformTrajectory
    gimbal: GimbalFrame
    camera: RgbdSensor | None  # None with camera.kind keypoints.
    keypoint_camera: KeypointCamera | None
    estimator: CuePoseEstimator
    pid: System | None  # ScheduledPid, or the controller passed in; None with script.
    selector: FlightModeSelector | None
    monitor: LandingMonitor
    uav_log: VectorLogSink
    platform_log: VectorLogSink
    command_log: VectorLogSink
    estimate_log: VectorLogSink
    mode_log: VectorLogSink | None
    visualizer: object | None = None  # MeshcatVisualizer, when built with meshcat.
    windowed_camera: WindowedCamera | None = None  # with camera.render_window
    camera_faults: CameraFaults | None = None  # with frame faults on
    frame_recorder: FrameRecorder | None = None  # with record_video
    wind: Wind | None = None  # with wind
    relative_state: RelativeStateEstimator | None = None  # with estimator.filter kalman
    odometry: UavOdometry | None = None  # with estimator.filter kalman
    kf_log: VectorLogSink | None = None  # the relative-state filter's log
    flight: UavFlight | None = None  # with inner_loop compiled
    # guidance.kind fused: the second camera's chain, on the pad marker.
    pad_chain: CameraChain | None = None

    def set_uav_state(self, root_context, x) -> None:
        """Puts the UAV at state x (12, UavPlant's layout) in the root context (at a tick
        time with the compiled flight, which holds it until the tick's step)."""
        if self.flight is not None:
            self.flight.set_state(self.flight.GetMyMutableContextFromRoot(root_context), x)
        else:
            self.plant.GetMyMutableContextFromRoot(root_context).SetContinuousState(x)

    def uav_state(self, root_context) -> np.ndarray:
        """The UAV's state (12) in the root context."""
        return self.plant.state_output_port().Eval(
            self.plant.GetMyContextFromRoot(root_context))


def command_schedule(scenario: Scenario) -> PiecewisePolynomial:
    """Zero-order hold of the scenario's command steps (zero before the first step)."""
    steps = scenario.commands
    breaks, samples = [], []
    if not steps or steps[0].t_s > 0:
        breaks.append(0.0)
        samples.append([0.0] * 4)
    for s in steps:
        breaks.append(s.t_s)
        samples.append([s.roll_pct, s.pitch_pct, s.yaw_pct, s.throttle_pct])
    end = max(scenario.duration_s, breaks[-1]) + 1.0
    breaks.append(end)
    samples.append(samples[-1])
    return PiecewisePolynomial.ZeroOrderHold(breaks, np.array(samples).T)


def build_landing_diagram(scenario: Scenario, *, meshcat=None,
                          controller: System | None = None,
                          record_video: str | Path | None = None,
                          follow_camera: bool = True,
                          action_replaces: str | None = None,
                          landing_target_link=None,
                          landing_target_frame: str = "body_frd") -> LandingDiagram:
    """Builds the whole scene for a (validated) scenario. meshcat: add a MeshcatVisualizer,
    and with follow_camera a ChaseCamera that keeps the live view on the landing (a
    recording only for a replay needs none: its page follows the landing itself).
    record_video: an .avi file to write the estimator's frames to (a FrameRecorder, the
    rendered camera only; close it after the run: ``LandingDiagram.frame_recorder``).

    controller: a system to fly instead of the scenario's ScheduledPid (closed loop only).
    It needs an input port ``cue_pose`` (10, the estimator's output) and an output port
    ``pid_command`` (4, % roll, pitch, yaw, throttle), like ScheduledPid; any of
    ``applied_command`` (4), ``overridden`` (4), ``uav_state`` (12) and ``setpoint_offset``
    (4) it declares is connected as for ScheduledPid. The flight mode selector still
    supervises it (take-off, scanning, safety, landing).

    action_replaces: ``"pid_command"`` or ``"command"`` (closed loop only) makes the
    diagram's input port ``action`` (4, %) the PID's command into the flight mode selector
    (which still supervises it), or the autopilot's command (the selector and PID still run
    beside it); the signal it replaces is the output port ``expert_command`` (4, %), and the
    UAV's odometry is the output port ``odometry`` (a learning environment's diagram).

    landing_target_link: a :class:`~drake_landing.mavlink.link.MavlinkLink` to send the cue
    pose estimator's output to as one LANDING_TARGET a tick (a LandingTargetSender, in
    landing_target_frame)."""
    _check_replacers(scenario, controller, action_replaces)
    builder = DiagramBuilder()
    world = _add_world(builder, scenario)
    uav = _add_uav(builder, scenario, world.scene_graph)
    views = guidance.views(scenario)
    chain = _add_camera_chain(builder, views[0], world, uav, record_video)
    pad_chain = _add_camera_chain(builder, views[1], world, uav, None, prefix="pad_") \
        if len(views) > 1 else None
    estimation = _add_estimation(builder, views[0], chain.estimator, uav,
                                 odometry_out=action_replaces is not None,
                                 pad_estimator=pad_chain.estimator if pad_chain else None)
    if scenario.control == "closed_loop":
        control = _add_control(builder, scenario, estimation, chain.estimator, uav,
                               controller, action_replaces)
    else:
        control = _add_script(builder, scenario)
    builder.Connect(control.command, uav.autopilot.command_input_port())
    monitor = _add_monitor(builder, scenario, uav, world)
    logs = _add_logs(builder, scenario, uav, world, control, estimation)
    if landing_target_link is not None:
        from drake_landing.mavlink.sender import add_landing_target_sender
        add_landing_target_sender(builder, scenario, chain.estimator.cue_pose_output_port(),
                                  uav.state, landing_target_link, landing_target_frame)
    builder.ExportOutput(uav.state, "uav_state")
    builder.ExportOutput(world.platform_state, "platform_state")
    visualizer = None
    if meshcat is not None:
        visualizer = _add_visualizer(builder, scenario, world, uav, meshcat, follow_camera)
    diagram = builder.Build()
    diagram.set_name("drake_landing")
    return LandingDiagram(
        diagram=diagram, scene_graph=world.scene_graph, plant=uav.plant,
        autopilot=uav.autopilot, platform=world.platform, gimbal=chain.gimbal,
        camera=chain.sensor, keypoint_camera=chain.keypoint_camera,
        estimator=chain.estimator, pid=control.pid, selector=control.selector,
        monitor=monitor, uav_log=logs.uav, platform_log=logs.platform,
        command_log=logs.command, estimate_log=logs.estimate, mode_log=control.mode_log,
        visualizer=visualizer, windowed_camera=chain.windowed,
        camera_faults=chain.camera_faults, frame_recorder=chain.recorder, wind=uav.wind,
        flight=uav.flight, relative_state=estimation.relative_state,
        odometry=estimation.odometry, kf_log=estimation.kf_log, pad_chain=pad_chain)


def _check_replacers(scenario: Scenario, controller, action_replaces) -> None:
    for name, replacer in (("a controller", controller), ("an action", action_replaces)):
        if replacer is not None and scenario.control != "closed_loop":
            raise ValueError(f"{name} replaces the PID of control: closed_loop (this "
                             f"scenario flies control: {scenario.control})")
    if action_replaces not in (None, "pid_command", "command"):
        raise ValueError("action_replaces must be 'pid_command' or 'command' (got "
                         f"{action_replaces!r})")


@dataclasses.dataclass
class World:
    """The scene and the platform's motion."""
    scene_graph: SceneGraph
    platform: PlatformTrajectory
    platform_state: OutputPort  # (12) the platform's state


def _add_world(builder: DiagramBuilder, scenario: Scenario) -> World:
    """SceneGraph with the ground (or sea), the platform's trajectory and its geometry."""
    scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
    add_ground(scene_graph, sea=scenario.platform.kind == "ship",
               textured=scenario.camera.realism == "realistic")
    platform = builder.AddNamedSystem(
        "platform_trajectory", PlatformTrajectory(scenario.platform, scenario.duration_s,
                                                  scenario.seed))
    geometry = builder.AddNamedSystem(
        "platform_geometry", PlatformGeometry(scene_graph, scenario.platform, scenario.cue,
                                              scenario.faults.occlusion_fraction,
                                              scenario.faults.distractor,
                                              guidance.pad_marker(scenario)))
    builder.Connect(platform.platform_state_output_port(),
                    geometry.platform_state_input_port())
    builder.Connect(geometry.geometry_pose_output_port(),
                    scene_graph.get_source_pose_port(geometry.source_id))
    return World(scene_graph, platform, platform.platform_state_output_port())


@dataclasses.dataclass
class UavBlocks:
    """The UAV's systems in a diagram: the compiled flight, or the reference's plant,
    autopilot and wind; and its geometry in the scene."""
    plant: UavPlant | UavFlight
    autopilot: Autopilot | UavFlight
    state: OutputPort  # (12) the UAV's state (UavPlant's layout)
    flight: UavFlight | None = None
    wind: Wind | None = None


def _add_uav(builder: DiagramBuilder, scenario: Scenario, scene_graph: SceneGraph
             ) -> UavBlocks:
    """The UAV's inner loop and rigid body (and the wind they fly in): one UavFlight
    (inner_loop compiled), or UavPlant, Autopilot and Wind under Drake's integrator; and
    its geometry in the scene."""
    if resolve_inner_loop(scenario.inner_loop, scenario.simulator) == "compiled":
        flight = builder.AddNamedSystem("uav_flight", UavFlight(
            FlightSetup.from_scenario(scenario), scenario.seed))
        uav = UavBlocks(plant=flight, autopilot=flight, state=flight.state_output_port(),
                        flight=flight)
    else:
        uav = _add_reference_uav(builder, scenario)
    geometry = builder.AddNamedSystem("uav_geometry", UavGeometry(scene_graph, scenario.uav))
    builder.Connect(uav.state, geometry.uav_state_input_port())
    builder.Connect(geometry.geometry_pose_output_port(),
                    scene_graph.get_source_pose_port(geometry.source_id))
    return uav


def _add_reference_uav(builder: DiagramBuilder, scenario: Scenario) -> UavBlocks:
    # The templated (scalar-convertible) reference systems cost 0.15 s to define: on use.
    from drake_landing.vehicle.autopilot import Autopilot
    from drake_landing.vehicle.plant import UavPlant
    inner_loop = InnerLoop.from_params(scenario.uav, scenario.autopilot)
    plant = builder.AddNamedSystem("uav_plant", UavPlant(inner_loop.model))
    autopilot = builder.AddNamedSystem("autopilot", Autopilot(inner_loop))
    builder.Connect(plant.state_output_port(), autopilot.uav_state_input_port())
    builder.Connect(autopilot.rotor_thrusts_output_port(), plant.rotor_thrusts_input_port())
    wind = None
    if wind_active(scenario.wind):
        airspeed, heading = mean_airspeed(scenario.platform, scenario.wind)
        wind = builder.AddNamedSystem("wind", Wind(
            scenario.wind, scenario.duration_s, scenario.seed, airspeed_mps=airspeed,
            airspeed_heading_rad=heading))
        builder.Connect(wind.wind_velocity_output_port(), plant.wind_velocity_input_port())
    return UavBlocks(plant=plant, autopilot=autopilot, state=plant.state_output_port(),
                     wind=wind)


@dataclasses.dataclass
class CameraChain:
    """The gimbal, the camera (rendered or keypoints) with its lens, sensor and faults, and
    the cue pose estimator that reads it."""
    gimbal: GimbalFrame
    estimator: CuePoseEstimator
    sensor: RgbdSensor | None = None
    keypoint_camera: KeypointCamera | None = None
    windowed: WindowedCamera | None = None
    camera_faults: CameraFaults | None = None
    recorder: FrameRecorder | None = None


def _add_camera_chain(builder: DiagramBuilder, scenario: Scenario, world: World,
                      uav: UavBlocks, record_video, prefix: str = "") -> CameraChain:
    """The gimbal on the UAV, the camera scenario.camera names and the estimator of
    scenario.cue (a view of guidance.views); prefix names a second chain's systems and
    ports."""
    if record_video is not None and scenario.camera.kind != "rendered":
        raise ValueError("recording a video needs camera.kind rendered (got "
                         f"{scenario.camera.kind!r})")
    gimbal = builder.AddNamedSystem(prefix + "gimbal", GimbalFrame(
        world.scene_graph, scenario.camera, prefix + "gimbal"))
    builder.Connect(uav.state, gimbal.uav_state_input_port())
    builder.Connect(gimbal.geometry_pose_output_port(),
                    world.scene_graph.get_source_pose_port(gimbal.source_id))
    K = camera_lib.opencv_camera_matrix(scenario.camera)
    setup = EstimatorSetup.from_scenario(scenario, K)
    if scenario.camera.kind == "rendered":
        chain = _add_rendered_camera(builder, scenario, world, gimbal, setup, record_video,
                                     prefix)
    else:
        chain = _add_keypoint_camera(builder, scenario, world, gimbal, setup, prefix)
    estimator = chain.estimator
    if chain.camera_faults is not None:
        builder.Connect(chain.camera_faults.frame_delivered_output_port(),
                        estimator.frame_info_input_port())
        builder.Connect(uav.state, chain.camera_faults.uav_state_input_port())
        builder.Connect(world.platform_state, chain.camera_faults.platform_state_input_port())
    builder.ExportOutput(estimator.cue_pose_output_port(), prefix + "cue_pose")
    builder.Connect(uav.state, estimator.uav_state_input_port())  # heading
    return chain


def _add_rendered_camera(builder: DiagramBuilder, scenario: Scenario, world: World,
                         gimbal: GimbalFrame, setup: EstimatorSetup, record_video,
                         prefix: str = "") -> CameraChain:
    """Drake's renderer and RgbdSensor on the gimbal (and a WindowedCamera around the cue
    with camera.render_window), each through the lens and sensor, frame faults, the
    estimator and a FrameRecorder."""
    cam = scenario.camera
    camera_lib.add_renderer(world.scene_graph)
    sensor = builder.AddNamedSystem(prefix + "camera",
                                    camera_lib.make_rgbd_sensor(cam, gimbal.frame_id))
    builder.Connect(world.scene_graph.get_query_output_port(),
                    sensor.query_object_input_port())
    image_port = _add_image_chain(builder, scenario, sensor.color_image_output_port(), prefix)
    builder.ExportOutput(image_port, prefix + "color_image")  # the whole frame
    windowed = None
    if cam.render_window:
        windowed = builder.AddNamedSystem(
            prefix + "windowed_camera", WindowedCamera(cam, gimbal.frame_id))
        builder.Connect(world.scene_graph.get_query_output_port(),
                        windowed.query_object_input_port())
        image_port = _add_image_chain(builder, scenario, windowed.color_image_output_port(),
                                      prefix + "windowed_", windowed.render_window_output_port())
        builder.ExportOutput(image_port, prefix + "estimator_image")  # what the estimator sees
    camera_faults = None
    if faults_lib.frame_faults_active(scenario.faults):
        camera_faults = builder.AddNamedSystem(prefix + "camera_faults", CameraFaults(
            "image", scenario.faults, scenario.seed, scenario.outer_loop_period_s,
            setup.K, scenario.cue, cam.width, cam.height))
        builder.Connect(image_port, camera_faults.frame_in_input_port())
        image_port = camera_faults.frame_out_output_port()
    estimator = builder.AddNamedSystem(prefix + "cue_pose_estimator",
                                       CuePoseEstimator(setup, source="image"))
    builder.Connect(image_port, estimator.color_image_input_port())
    recorder = None
    if record_video is not None:
        recorder = builder.AddNamedSystem(
            "frame_recorder", FrameRecorder(record_video, scenario.outer_loop_period_s))
        builder.Connect(image_port, recorder.color_image_input_port())
    if windowed is not None:
        builder.Connect(estimator.cue_box_output_port(), windowed.cue_box_input_port())
    return CameraChain(gimbal, estimator, sensor=sensor, windowed=windowed,
                       camera_faults=camera_faults, recorder=recorder)


def _add_image_chain(builder: DiagramBuilder, scenario: Scenario, image_port: OutputPort,
                     prefix: str, window_port: OutputPort | None = None) -> OutputPort:
    """A render to the estimator's image: a supersampled render averaged, a pinhole canvas
    turned into the calibrated lens's image, the sensor's blur and noise."""
    cam = scenario.camera
    lens = camera_lib.camera_lens(cam)
    if cam.supersample > 1:
        downsampler = builder.AddNamedSystem(
            prefix + "image_downsampler",
            ImageDownsampler(cam.supersample, lens.canvas_width, lens.canvas_height))
        builder.Connect(image_port, downsampler.image_in_input_port())
        image_port = downsampler.image_out_output_port()
    if lens.distorted:
        distortion = builder.AddNamedSystem(prefix + "lens_distortion", LensDistortion(lens))
        builder.Connect(image_port, distortion.canvas_input_port())
        image_port = distortion.color_image_output_port()
    sensor_params = SensorParams(cam.blur_sigma_px, cam.full_well_e, cam.read_noise_e)
    if sensor_params.active:
        exposure = builder.AddNamedSystem(prefix + "camera_sensor", CameraSensor(
            sensor_params, scenario.seed, scenario.outer_loop_period_s, cam.width,
            cam.height, cam.supersample))
        builder.Connect(image_port, exposure.image_in_input_port())
        if window_port is not None and not lens.distorted:
            builder.Connect(window_port, exposure.render_window_input_port())
        image_port = exposure.image_out_output_port()
    return image_port


def _add_keypoint_camera(builder: DiagramBuilder, scenario: Scenario, world: World,
                         gimbal: GimbalFrame, setup: EstimatorSetup, prefix: str = ""
                         ) -> CameraChain:
    """The cue's corners projected through the lens (no renderer), frame faults and the
    estimator."""
    keypoint_camera = builder.AddNamedSystem(prefix + "keypoint_camera", KeypointCamera(
        setup.K, scenario.camera, scenario.cue, scenario.outer_loop_period_s,
        scenario.seed, scenario.faults.occlusion_fraction, setup.distortion,
        setup.distortion_model))
    builder.Connect(gimbal.X_WG_output_port(), keypoint_camera.X_WG_input_port())
    builder.Connect(world.platform_state, keypoint_camera.platform_state_input_port())
    keypoints_port = keypoint_camera.keypoints_output_port()
    camera_faults = None
    if faults_lib.frame_faults_active(scenario.faults):
        camera_faults = builder.AddNamedSystem(prefix + "camera_faults", CameraFaults(
            "keypoints", scenario.faults, scenario.seed, scenario.outer_loop_period_s,
            cue=scenario.cue))
        builder.Connect(keypoints_port, camera_faults.frame_in_input_port())
        keypoints_port = camera_faults.frame_out_output_port()
    estimator = builder.AddNamedSystem(prefix + "cue_pose_estimator",
                                       CuePoseEstimator(setup, source="keypoints"))
    builder.Connect(keypoints_port, estimator.keypoints_input_port())
    return CameraChain(gimbal, estimator, keypoint_camera=keypoint_camera,
                       camera_faults=camera_faults)


@dataclasses.dataclass
class Estimation:
    """The UAV's odometry and the relative-state filter (estimator.filter kalman), and the
    pose the controllers and the log take."""
    pose: OutputPort  # (10) the cue pose the controllers fly on
    odometry: UavOdometry | None = None
    relative_state: RelativeStateEstimator | None = None
    kf_log: VectorLogSink | None = None


def _add_estimation(builder: DiagramBuilder, scenario: Scenario,
                    estimator: CuePoseEstimator, uav: UavBlocks, odometry_out: bool,
                    pad_estimator: CuePoseEstimator | None = None) -> Estimation:
    """Odometry (for the filter, or exported as ``odometry`` with odometry_out) and the
    relative-state filter on the estimator's raw poses (and the pad marker's estimator's,
    fused: guidance.kind fused), in a closed loop."""
    estimation = Estimation(pose=estimator.cue_pose_output_port())
    closed = scenario.control == "closed_loop"
    kalman = closed and scenario.estimator.filter == "kalman"
    period = scenario.outer_loop_period_s
    if closed and (kalman or odometry_out):
        estimation.odometry = builder.AddNamedSystem("odometry", UavOdometry(
            scenario.odometry, scenario.seed, period))
        builder.Connect(uav.state, estimation.odometry.uav_state_input_port())
    if odometry_out:
        builder.ExportOutput(estimation.odometry.odometry_output_port(), "odometry")
    if kalman:
        relative_state = builder.AddNamedSystem(
            "relative_state_estimator",
            RelativeStateEstimator(RelativeStateSetup.from_scenario(scenario)))
        builder.Connect(estimator.raw_cue_pose_output_port(),
                        relative_state.measurement_input_port())
        builder.Connect(estimator.raw_capture_time_output_port(),
                        relative_state.measurement_time_input_port())
        if pad_estimator is not None:
            builder.Connect(pad_estimator.raw_cue_pose_output_port(),
                            relative_state.pad_measurement_input_port())
            builder.Connect(pad_estimator.raw_capture_time_output_port(),
                            relative_state.pad_measurement_time_input_port())
        builder.Connect(estimation.odometry.odometry_output_port(),
                        relative_state.odometry_input_port())
        estimation.relative_state = relative_state
        estimation.pose = relative_state.cue_pose_output_port()
        estimation.kf_log = LogVectorOutput(relative_state.kf_log_output_port(), builder,
                                            period)
        estimation.kf_log.set_name("kf_log")
    return estimation


@dataclasses.dataclass
class Control:
    """What commands the autopilot: the PID under the flight mode selector, or a script."""
    command: OutputPort  # (4) % roll, pitch, yaw, throttle into the autopilot
    pid: System | None = None
    selector: FlightModeSelector | None = None
    mode_log: VectorLogSink | None = None


def _add_script(builder: DiagramBuilder, scenario: Scenario) -> Control:
    """control: script: the scenario's open-loop commands."""
    commands = builder.AddNamedSystem("commands", TrajectorySource(command_schedule(scenario)))
    return Control(command=commands.get_output_port())


def _add_control(builder: DiagramBuilder, scenario: Scenario, estimation: Estimation,
                 estimator: CuePoseEstimator, uav: UavBlocks, controller: System | None,
                 action_replaces: str | None) -> Control:
    """The ScheduledPid (or the controller passed in) under the FlightModeSelector, on the
    estimation's pose; an ``action`` input in place of the PID's or the selector's
    command with action_replaces."""
    period = scenario.outer_loop_period_s
    if controller is None:
        pid = builder.AddNamedSystem("scheduled_pid",
                                     ScheduledPid(PidSetup.from_scenario(scenario)))
    else:
        pid = builder.AddSystem(_checked_controller(controller))
    selector = builder.AddNamedSystem(
        "flight_mode_selector", FlightModeSelector(ModeParams.from_scenario(scenario), period))
    builder.Connect(estimation.pose, pid.GetInputPort("cue_pose"))
    builder.Connect(estimation.pose, selector.cue_pose_input_port())
    action = None
    if action_replaces is not None:
        action = builder.AddNamedSystem("action", PassThrough(4))
        builder.ExportInput(action.get_input_port(), "action")
    if action_replaces == "pid_command":
        builder.Connect(action.get_output_port(), selector.pid_command_input_port())
        builder.ExportOutput(pid.GetOutputPort("pid_command"), "expert_command")
    else:
        builder.Connect(pid.GetOutputPort("pid_command"), selector.pid_command_input_port())
    _connect_pid(builder, pid, selector, estimation, estimator, uav)
    command = selector.command_output_port()
    if action_replaces == "command":
        builder.ExportOutput(command, "expert_command")
        command = action.get_output_port()
    mode_log = LogVectorOutput(selector.mode_output_port(), builder, period)
    mode_log.set_name("mode_log")
    builder.ExportOutput(selector.mode_output_port(), "mode")
    # Unconnected in a landing (zero offset); drake_landing.loop steps it.
    if pid.HasInputPort("setpoint_offset"):
        builder.ExportInput(pid.GetInputPort("setpoint_offset"), "setpoint_offset")
    return Control(command=command, pid=pid, selector=selector, mode_log=mode_log)


def _checked_controller(controller: System) -> System:
    for name, kind in (("cue_pose", "input"), ("pid_command", "output")):
        has = controller.HasInputPort if kind == "input" else controller.HasOutputPort
        if not has(name):
            raise ValueError(f"the controller {controller.get_name()!r} has no "
                             f"{kind} port named {name!r}")
    return controller


def _connect_pid(builder: DiagramBuilder, pid: System, selector: FlightModeSelector,
                 estimation: Estimation, estimator: CuePoseEstimator, uav: UavBlocks
                 ) -> None:
    """The PID's feedback, and the selector's inputs from the PID and the filter. A
    controller passed in gets those of ScheduledPid's optional ports it declares."""
    sources = {"applied_command": selector.command_output_port(),
               "overridden": selector.overridden_output_port(),
               "uav_state": uav.state}
    for name, source in sources.items():
        if pid.HasInputPort(name):
            builder.Connect(source, pid.GetInputPort(name))
    if pid.HasOutputPort("platform_velocity"):
        builder.Connect(pid.GetOutputPort("platform_velocity"),
                        selector.platform_velocity_input_port())
    relative_state = estimation.relative_state
    if relative_state is not None:
        # The filter's estimate is predicted to now: no frame age to soften gains for.
        if pid.HasInputPort("disturbance_accel"):
            builder.Connect(relative_state.disturbance_accel_output_port(),
                            pid.GetInputPort("disturbance_accel"))
        builder.Connect(relative_state.cue_prediction_output_port(),
                        selector.cue_prediction_input_port())
        builder.Connect(relative_state.platform_motion_output_port(),
                        selector.platform_motion_input_port())
        if pid.HasInputPort("platform_motion"):
            builder.Connect(relative_state.platform_motion_output_port(),
                            pid.GetInputPort("platform_motion"))
    elif pid.HasInputPort("frame_age"):
        builder.Connect(estimator.frame_age_output_port(), pid.GetInputPort("frame_age"))
    if pid.HasOutputPort("disturbance_tilt"):
        builder.Connect(pid.GetOutputPort("disturbance_tilt"),
                        selector.disturbance_tilt_input_port())
    builder.Connect(uav.state, selector.uav_state_input_port())
    if relative_state is not None and relative_state.setup.kf.wave_sigma()[2] > 0:
        builder.Connect(relative_state.deck_heave_output_port(),
                        selector.deck_heave_input_port())
        if pid.HasInputPort("deck_heave"):
            builder.Connect(relative_state.deck_heave_output_port(),
                            pid.GetInputPort("deck_heave"))


def _add_monitor(builder: DiagramBuilder, scenario: Scenario, uav: UavBlocks, world: World
                 ) -> LandingMonitor:
    # With the compiled flight the touchdown is found in its kernel: the monitor judges it.
    monitor = builder.AddNamedSystem("landing_monitor", LandingMonitor(
        TouchdownGeometry.from_scenario(scenario), witnesses=uav.flight is None))
    builder.Connect(uav.state, monitor.uav_state_input_port())
    builder.Connect(world.platform_state, monitor.platform_state_input_port())
    return monitor


@dataclasses.dataclass
class Logs:
    """The histories a run writes to log.csv, one sample a tick."""
    uav: VectorLogSink
    platform: VectorLogSink
    command: VectorLogSink
    estimate: VectorLogSink


def _add_logs(builder: DiagramBuilder, scenario: Scenario, uav: UavBlocks, world: World,
              control: Control, estimation: Estimation) -> Logs:
    period = scenario.outer_loop_period_s
    # The estimation chain's pose: the relative-state filter's with kalman.
    sources = (("uav_log", uav.state), ("platform_log", world.platform_state),
               ("command_log", control.command), ("estimate_log", estimation.pose))
    sinks = []
    for name, port in sources:
        sink = LogVectorOutput(port, builder, period)
        sink.set_name(name)
        sinks.append(sink)
    return Logs(*sinks)


def _add_visualizer(builder: DiagramBuilder, scenario: Scenario, world: World,
                    uav: UavBlocks, meshcat, follow_camera: bool):
    """A MeshcatVisualizer of the scene (a ship's with the sea about it), and a
    ChaseCamera on the landing."""
    from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role
    motion = world.platform.path.deck_motion
    if motion is not None:
        sea = builder.AddNamedSystem("sea_surface", SeaSurface(world.scene_graph, motion))
        builder.Connect(world.platform_state, sea.platform_state_input_port())
        builder.Connect(sea.geometry_pose_output_port(),
                        world.scene_graph.get_source_pose_port(sea.source_id))
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, world.scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration))
    if follow_camera:
        chase = builder.AddNamedSystem(
            "chase_camera", ChaseCamera(meshcat, scenario.cue, scenario.outer_loop_period_s))
        builder.Connect(uav.state, chase.uav_state_input_port())
        builder.Connect(world.platform_state, chase.platform_state_input_port())
    return visualizer
