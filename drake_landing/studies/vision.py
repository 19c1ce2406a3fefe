"""Rendering the cue from chosen relative poses, and the vision studies built on it (the
paper's motion-capture validation, the detection range), for the analysis scripts,
benchmarks and notebooks. The renderer is the same diagram the simulator flies, with a
stationary platform shown as the cue on its post alone (the paper's motion-capture set-up;
the vehicle would hide the board from below its deck), and the UAV placed so that its
gimballed camera has the requested pose relative to the cue."""

from __future__ import annotations

import math
import time

import cv2
import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from drake_landing.camera import camera_model
from drake_landing.camera.keypoint_camera import X_GC
from drake_landing.cue_pose import pose_filter
from drake_landing.cue_pose.estimator import (
    measure_frame,
    measure_frame_points,
    tracked_points,
)
from drake_landing.cues import corner_detection
from drake_landing.cues import model as cue_model
from drake_landing.cues.base import frame_for
from drake_landing.scenario.loading import load_scenario
from drake_landing.scenario.schema import Scenario
from drake_landing.sim.diagram import build_landing_diagram
from drake_landing.world.platform_trajectory import X_WQ_from_state


class CueRenderer:
    """Renders grey frames of the cue seen from relative poses (fwd, side, vert, yaw) in the
    estimator's convention (drake_landing.cue_pose.pose)."""

    def __init__(self, scenario: Scenario | None = None, overrides: list[str] = ()):
        base = ["platform.kind: stationary", "platform.speed_mps: 0", "camera.kind: rendered",
                "platform.show_vehicle: false"]
        if scenario is None:
            scenario = load_scenario(None, [*base, *overrides])
        self.scenario = scenario
        self.landing = build_landing_diagram(scenario)
        self.context = self.landing.diagram.CreateDefaultContext()
        self.X_WQ = X_WQ_from_state(self.landing.platform.path.state(0.0), scenario.cue)
        self.setup = self.landing.estimator.setup
        self._image_port = self.landing.diagram.GetOutputPort("color_image")

    def uav_state_for(self, fwd: float, side: float, vert: float, yaw: float) -> np.ndarray:
        """The UAV state whose gimballed camera sees the cue from this relative pose."""
        X_QC = RigidTransform(RollPitchYaw(0.0, yaw, 0.0), [-side, -vert, -fwd])
        X_WG = self.X_WQ @ X_QC @ X_GC.inverse()
        yaw_W = RollPitchYaw(X_WG.rotation()).yaw_angle()
        cam = self.scenario.camera
        offset_W = np.array([math.cos(yaw_W) * cam.offset_forward_m,
                             math.sin(yaw_W) * cam.offset_forward_m, cam.offset_up_m])
        x = np.zeros(12)
        x[:3] = X_WG.translation() - offset_W
        x[5] = yaw_W
        return x

    def truth(self) -> np.ndarray:
        """The camera's ground-truth pose relative to the cue in the current context (of
        its mount's level frame, for a camera pitched on it)."""
        X_WC = self.landing.camera.body_pose_in_world_output_port().Eval(
            self.landing.camera.GetMyContextFromRoot(self.context))
        if self.setup.R_LC is not None:
            X_WC = X_WC @ RigidTransform(RotationMatrix(self.setup.R_LC.T), [0.0, 0.0, 0.0])
        return cue_model.relative_pose(X_WC, self.X_WQ)

    def render(self, fwd: float, side: float, vert: float, yaw: float):
        """(image, ground truth [fwd, side, vert, yaw]) for that relative pose: grey, or RGB
        for a colour cue (the cue plug-in's ``image``)."""
        x = self.uav_state_for(fwd, side, vert, yaw)
        self.landing.set_uav_state(self.context, x)
        rgba = np.asarray(self._image_port.Eval(self.context).data)
        return frame_for(self.setup.cue, rgba), self.truth()

    def board_in_view(self, fwd: float, side: float, vert: float, yaw: float,
                      margin_px: float = 10.0) -> bool:
        """Whether the 4 x 4 squares (not just the inner corners) project inside the image."""
        cue = self.scenario.cue
        sx, sy = cue.cols / 2 * cue.square_m, cue.rows / 2 * cue.square_m
        outline = np.array([[-sx, -sy, 0], [sx, -sy, 0], [sx, sy, 0], [-sx, sy, 0]])
        R_QC = RollPitchYaw(0.0, yaw, 0.0).ToRotationMatrix().matrix()
        p_QC = np.array([-side, -vert, -fwd])
        p_C = (outline - p_QC) @ R_QC  # R_CQ (p_Q - p_QC), row form
        if np.any(p_C[:, 2] <= 0.1):
            return False
        K = self.setup.K
        uv = p_C[:, :2] / p_C[:, 2:] * [K[0, 0], K[1, 1]] + K[:2, 2]
        w, h = self.scenario.camera.width, self.scenario.camera.height
        return bool(np.all((uv[:, 0] > margin_px) & (uv[:, 0] < w - 1 - margin_px)
                           & (uv[:, 1] > margin_px) & (uv[:, 1] < h - 1 - margin_px)))

    def tracking_box(self, truth: np.ndarray) -> tuple[float, float, float, float]:
        """The box a tracker would hold for a ground-truth pose: that of the points that
        frame it (the checkerboard's inner corners)."""
        return corner_detection.corner_box(
            self.projected_corners(truth)[:self.setup.cue.n_track_points])

    def projected_corners(self, truth: np.ndarray) -> np.ndarray:
        """Where the cue's points really are in the image, for a ground-truth pose."""
        fwd, side, vert, yaw = truth
        R_CQ = RollPitchYaw(0.0, yaw, 0.0).ToRotationMatrix().matrix().T
        if self.setup.R_LC is not None:  # a camera pitched on its mount
            R_CQ = self.setup.R_LC.T @ R_CQ
        t_C = -R_CQ @ np.array([-side, -vert, -fwd])
        return camera_model.project(self.setup.K, R_CQ, t_C, self.setup.corners_Q)


# Validation against ground truth (analysis/vision_validation.py).
BINS_M = (1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0, 25.0)
WRONG_GRID_PX = 3.0


def sample_poses(renderer: CueRenderer, n: int, rng: np.random.Generator) -> list[tuple]:
    """n poses spread over the distance bins, each with the whole board in view."""
    poses = []
    per_bin = int(math.ceil(n / len(BINS_M)))
    for d in BINS_M:
        got = 0
        while got < per_bin:
            fwd = d * rng.uniform(0.97, 1.03)
            pose = (fwd, rng.uniform(-2, 2), rng.uniform(-1, 1), math.radians(rng.uniform(-30, 30)))
            if renderer.board_in_view(*pose):
                poses.append(pose)
                got += 1
    return poses


def measure(renderer: CueRenderer, pose, prior_box):
    """One rendered frame through the estimator: (estimate, truth, ms, wrong grid accepted)."""
    grey, truth = renderer.render(*pose)
    t0 = time.perf_counter()
    estimate, corners = measure_frame(renderer.setup, grey, None, prior_box)
    elapsed_ms = (time.perf_counter() - t0) * 1e3
    return estimate, truth, elapsed_ms, wrong_points(renderer, corners, truth)


def wrong_points(renderer: CueRenderer, corners, truth) -> bool:
    """Whether accepted points are more than WRONG_GRID_PX from where the cue's points really
    are: point by point in order for a whole set; for a partial one (a plug-in that sees
    part of its points) each against the nearest true point."""
    if corners is None:
        return False
    expected = renderer.projected_corners(truth)
    if len(corners) == len(expected):
        return bool(np.max(np.linalg.norm(corners - expected, axis=1)) > WRONG_GRID_PX)
    gaps = np.linalg.norm(corners[:, None, :] - expected[None, :, :], axis=2).min(axis=1)
    return bool(gaps.max() > WRONG_GRID_PX)


def validate(renderer: CueRenderer, n_poses: int, seed: int) -> dict:
    """The validation study: n_poses random poses over the distance bins, cold and tracked; a JSON-
    ready dict."""
    rng = np.random.default_rng(seed)
    records = []
    for pose in sample_poses(renderer, n_poses, rng):
        # The prior a tracker would hold: the corners seen from 5 % further away.
        farther = (pose[0] * 1.05, *pose[1:])
        prior = renderer.tracking_box(np.array(farther))
        cold, truth, cold_ms, cold_wrong = measure(renderer, pose, None)
        tracked, _, tracked_ms, tracked_wrong = measure(renderer, pose, prior)
        records.append(dict(pose=pose, truth=truth, cold=cold, tracked=tracked,
                            cold_ms=cold_ms, tracked_ms=tracked_ms,
                            wrong=cold_wrong or tracked_wrong))
    bins = []
    for d in BINS_M:
        rs = [r for r in records if abs(r["pose"][0] / d - 1) < 0.05]
        errors = np.array([r["tracked"].as_array() - r["truth"] for r in rs
                           if r["tracked"] is not None]).reshape(-1, 4)
        absolute = np.abs(errors)

        def stat(column, fn, scale=1.0, absolute=absolute):
            return float(fn(absolute[:, column]) * scale) if len(absolute) else None

        bins.append({
            "distance_m": d, "n": len(rs),
            "detection_rate": float(np.mean([r["tracked"] is not None for r in rs])),
            "cold_detection_rate": float(np.mean([r["cold"] is not None for r in rs])),
            "fwd_err_median_m": stat(0, np.median), "fwd_err_max_m": stat(0, np.max),
            "side_err_median_m": stat(1, np.median), "side_err_max_m": stat(1, np.max),
            "vert_err_median_m": stat(2, np.median), "vert_err_max_m": stat(2, np.max),
            "yaw_err_median_deg": stat(3, np.median, 180 / math.pi),
            "yaw_err_max_deg": stat(3, np.max, 180 / math.pi),
            "flips": int(np.sum(absolute[:, 3] > math.radians(10))) if len(absolute) else 0,
            "wrong_grid_accepted": int(sum(r["wrong"] for r in rs)),
            "cold_ms_median": float(np.median([r["cold_ms"] for r in rs])),
            "tracked_ms_median": float(np.median([r["tracked_ms"] for r in rs])),
        })
    cam = renderer.scenario.camera
    return {"resolution": [cam.width, cam.height], "hfov_deg": cam.hfov_deg,
            "supersample": cam.supersample, "square_m": renderer.scenario.cue.square_m,
            "n_poses": len(records), "seed": seed,
            "max_frame_ms": float(max(max(r["cold_ms"], r["tracked_ms"]) for r in records)),
            "bins": bins}


def approach(renderer: CueRenderer, seconds: float = 12.0) -> dict:
    """A flown approach at 10 Hz: 12 m to 1 m ahead, weaving sideways and in yaw."""
    params = renderer.setup.estimator
    t = np.arange(0.0, seconds, 0.1)
    s = t / seconds
    fwd = 12.0 - 11.0 * s
    side = 0.6 * np.sin(2 * math.pi * 0.15 * t) * (0.3 + 0.7 * (fwd / 12))
    vert = 0.15 * np.sin(2 * math.pi * 0.1 * t)
    yaw = np.radians(8.0 * np.sin(2 * math.pi * 0.12 * t + 0.5))
    state = pose_filter.initial_state(params.filter_window)
    truth, raw, filtered = [], [], []
    prior = None
    for k in range(len(t)):
        grey, tr = renderer.render(fwd[k], side[k], vert[k], yaw[k])
        estimate, corners, points = measure_frame_points(renderer.setup, grey, None, prior)
        truth.append(tr)
        if estimate is None:
            raw.append(np.full(4, np.nan))
            filtered.append(np.full(4, np.nan))
            prior = None
            continue
        prior = corner_detection.corner_box(tracked_points(renderer.setup, points))
        state, out = pose_filter.filter_step(state, estimate.as_array(), params)
        raw.append(estimate.as_array())
        filtered.append(out.value if out.active else np.full(4, np.nan))
    return {"t": t, "truth": np.array(truth), "raw": np.array(raw),
            "filtered": np.array(filtered)}


def approach_figure(track: dict):
    """The paper's validation figure: estimate (raw and filtered) against ground truth
    along :func:`approach`. Returns a matplotlib Figure."""
    from matplotlib.figure import Figure
    names = [("forward Z (m)", 1.0), ("sideward X (m)", 1.0), ("vertical Y (m)", 1.0),
             ("relative yaw (deg)", 180 / math.pi)]
    fig = Figure(figsize=(8, 10))
    axes = fig.subplots(4, 1, sharex=True)
    for i, (ax, (name, scale)) in enumerate(zip(axes, names)):
        ax.plot(track["t"], track["truth"][:, i] * scale, "b-", label="ground truth")
        ax.plot(track["t"], track["raw"][:, i] * scale, "r.", ms=3, label="estimate (raw)")
        ax.plot(track["t"], track["filtered"][:, i] * scale, "g-",
                label="estimate (moving-average filter)")
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time (s): approach from 12 m to 1 m")
    fig.tight_layout()
    return fig


def validation_markdown(result: dict) -> str:
    """The validation study's table, one row per distance bin."""
    w, h = result["resolution"]
    lines = [f"Vision validation, {w}x{h}, HFOV {result['hfov_deg']} deg, supersample "
             f"{result['supersample']}, {result['n_poses']} poses (seed {result['seed']}). "
             "Errors are absolute, tracked estimates, no filter.", "",
             "| distance (m) | n | detected (tracked / cold) | fwd med / max (cm) | "
             "side med / max (cm) | vert med / max (cm) | yaw med / max (deg) | flips | "
             "wrong grids |", "|---|---|---|---|---|---|---|---|---|"]

    def cm(v):
        return "-" if v is None else f"{100 * v:.1f}"

    for b in result["bins"]:
        yaw = "-" if b["yaw_err_median_deg"] is None else (
            f"{b['yaw_err_median_deg']:.2f} / {b['yaw_err_max_deg']:.2f}")
        lines.append(
            f"| {b['distance_m']:g} | {b['n']} | {100 * b['detection_rate']:.0f} % / "
            f"{100 * b['cold_detection_rate']:.0f} % | {cm(b['fwd_err_median_m'])} / "
            f"{cm(b['fwd_err_max_m'])} | {cm(b['side_err_median_m'])} / "
            f"{cm(b['side_err_max_m'])} | {cm(b['vert_err_median_m'])} / "
            f"{cm(b['vert_err_max_m'])} | {yaw} | {b['flips']} | {b['wrong_grid_accepted']} |")
    return "\n".join(lines) + "\n"



# Detection range (analysis/detection_range.py).
def distances(start: float = 2.0, stop: float = 120.0):
    """The range study's distances (m): finer steps near, coarser far."""
    d = start
    while d <= stop:
        yield d
        d += 0.25 if d < 10 else (0.5 if d < 30 else 1.0)


def max_range(renderer: CueRenderer) -> tuple[float, list[dict]]:
    """Backs away head-on from 2 m while tracking: (last distance with a correct pose, trace)."""
    prior = None
    last_ok = 0.0
    trace = []
    for d in distances():
        grey, truth = renderer.render(d, 0.1, 0.0, 0.0)
        estimate, corners, points = measure_frame_points(renderer.setup, grey, None, prior)
        ok = estimate is not None and not wrong_points(renderer, corners, truth)
        trace.append({"distance_m": d, "ok": bool(ok),
                      "fwd_err_m": None if estimate is None else float(estimate.fwd - truth[0])})
        if not ok:
            break
        last_ok = d
        prior = corner_detection.corner_box(tracked_points(renderer.setup, points))
    return last_ok, trace


FAULT_KINDS = ("none", "noise", "salt_pepper", "motion_blur", "under_exposed", "over_exposed",
               "jpeg", "absent", "occluded")


def fault_sweep(frames: int = 2000, seed: int = 0, side_range_m: float = 6.0) -> dict:
    """The estimator on rendered 720p frames with the fault layer's image faults and the
    distractor board always in the scene: each frame a random pose 1.5-12 m from the cue and
    one fault in turn (FAULT_KINDS; ``absent``: the camera turned 50-85 deg away, the cue out
    of view; ``occluded``: a bar over a quarter of the board). Counts the frames, the
    accepted estimates and the false ones among them (more than 0.5 m off in forward or
    vertical distance, or in side within side_range_m, where the flight modes use it), with
    the yaw prior the estimator flies with. Returns per kind and in total."""
    from drake_landing.camera.faults import degrade_image
    from drake_landing.camera.settings import FaultsConfig
    renderers = {
        False: CueRenderer(overrides=["camera.width: 1280", "camera.height: 720",
                                      "camera.render_window: false", "faults.distractor: true"]),
        True: CueRenderer(overrides=["camera.width: 1280", "camera.height: 720",
                                     "camera.render_window: false", "faults.distractor: true",
                                     "faults.occlusion_fraction: 0.25"])}
    configs = {"noise": FaultsConfig(pixel_noise_std=10.0),
               "salt_pepper": FaultsConfig(salt_pepper_fraction=0.01),
               "motion_blur": FaultsConfig(motion_blur=True),
               "under_exposed": FaultsConfig(exposure=0.3),
               "over_exposed": FaultsConfig(exposure=2.5),
               "jpeg": FaultsConfig(jpeg_quality=15)}
    rng = np.random.default_rng(seed)
    stats = {k: {"frames": 0, "accepted": 0, "false": 0} for k in FAULT_KINDS}
    worst = []
    start = time.perf_counter()
    for i in range(frames):
        kind = FAULT_KINDS[i % len(FAULT_KINDS)]
        renderer = renderers[kind == "occluded"]
        fwd = rng.uniform(1.5, 12.0)
        side = rng.uniform(-0.1, 0.1) * fwd
        vert, yaw = rng.uniform(-0.5, 0.3), rng.uniform(-0.3, 0.3)
        if kind == "absent":
            yaw = float(rng.choice([-1.0, 1.0]) * rng.uniform(0.9, 1.5))
        x = renderer.uav_state_for(fwd, side, vert, yaw)
        renderer.landing.set_uav_state(renderer.context, x)
        rgba = np.asarray(renderer._image_port.Eval(renderer.context).data)
        truth = renderer.truth()
        if kind in configs:
            blur = (rng.uniform(-12.0, 12.0), rng.uniform(-4.0, 4.0))
            rgba = degrade_image(rgba, configs[kind], seed, i, blur)
        grey = cv2.cvtColor(rgba, cv2.COLOR_RGBA2GRAY)
        setup = renderer.setup
        pose, _ = measure_frame(setup, grey, None, None, (truth[3], setup.yaw_prior_sigma_rad))
        s = stats[kind]
        s["frames"] += 1
        if pose is None:
            continue
        s["accepted"] += 1
        off = [abs(pose.fwd - truth[0]), abs(pose.vert - truth[2])]
        if truth[0] <= side_range_m:
            off.append(abs(pose.side - truth[1]))
        if max(off) > 0.5:
            s["false"] += 1
            worst.append({"kind": kind, "truth": truth.tolist(), "estimate":
                          pose.as_array().tolist()})
    total = {k: sum(s[k] for s in stats.values()) for k in ("frames", "accepted", "false")}
    return {"per_kind": stats, "total": total, "false_examples": worst[:20],
            "wall_time_s": time.perf_counter() - start}


def occlude_quarter(renderer: CueRenderer, grey: np.ndarray, truth) -> np.ndarray:
    """The frame with the top-left quarter of the cue's pattern (as the UAV sees it) painted
    over in the backing's grey: a quarter of the board occluded."""
    cue = renderer.setup.cue
    w = cue.pattern_width_m
    margin = 0.5 * (cue.panel_size_m - w)
    quarter = np.array([[-w / 2 - margin, -w / 2 - margin, 0.0], [0.0, -w / 2 - margin, 0.0],
                        [0.0, 0.0, 0.0], [-w / 2 - margin, 0.0, 0.0]])
    fwd, side, vert, yaw = truth
    R_CQ = RollPitchYaw(0.0, yaw, 0.0).ToRotationMatrix().matrix().T
    t_C = -R_CQ @ np.array([-side, -vert, -fwd])
    uv = camera_model.project(renderer.setup.K, R_CQ, t_C, quarter)
    out = grey.copy()
    cv2.fillConvexPoly(out, np.round(uv).astype(np.int32), (90,) * (3 if out.ndim == 3 else 1))
    return out


def occlusion_trial(renderer: CueRenderer, pose) -> tuple:
    """One rendered frame with a quarter of the pattern occluded, through the estimator:
    (estimate or None, truth, points used)."""
    grey, truth = renderer.render(*pose)
    estimate, corners = measure_frame(renderer.setup, occlude_quarter(renderer, grey, truth),
                                      None, None)
    return estimate, truth, corners
