"""A run's log: the rows of ``log.csv`` from the logged histories, and what is counted
from them for ``result.json`` (cue losses, false poses, the final approach's oscillation,
the mode timeline)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from drake_landing.camera.gimbal_frame import X_WG_from_state
from drake_landing.camera.keypoint_camera import X_GC
from drake_landing.cue_pose.layout import CuePoseVector
from drake_landing.cues import model as cue_model
from drake_landing.estimation.relative_state import STATE_FIELDS
from drake_landing.estimation.relative_state_estimator import KF_LOG_SIZE
from drake_landing.monitor.landing_monitor import relative_to_pad
from drake_landing.world.platform_trajectory import X_WQ_from_state

LOG_COLUMNS = (
    "t",
    "uav_x", "uav_y", "uav_z", "uav_roll", "uav_pitch", "uav_yaw",
    "uav_vx", "uav_vy", "uav_vz",
    "platform_x", "platform_y", "platform_z", "platform_yaw", "platform_vx", "platform_vy",
    "platform_vz", "platform_roll", "platform_pitch",
    "rel_forward", "rel_side", "rel_up",
    "est_valid", "est_fwd", "est_side", "est_vert", "est_yaw", "est_filter_active",
    "true_fwd", "true_side", "true_vert", "true_yaw",
    "mode",
    "cmd_roll", "cmd_pitch", "cmd_yaw", "cmd_throttle",
    "cue_lost_s", "event",
    # The relative-state filter (estimator.filter kalman; NaN otherwise): its state, their
    # standard deviations, the frame's normalized innovation squared and what became of it
    # (1 fused, 2 fused on its mirrored branch, -1 refused, 0 no new frame).
    *(f"kf_{name}" for name in STATE_FIELDS), *(f"kf_sigma_{name}" for name in STATE_FIELDS),
    "kf_nis", "kf_frame",
)


def true_cue_pose(scenario, uav_state, platform_state) -> np.ndarray:
    """Ground truth of what the estimator measures: [fwd, side, vert, yaw]."""
    X_WC = X_WG_from_state(uav_state, scenario.camera) @ X_GC
    X_WQ = X_WQ_from_state(platform_state, scenario.cue)
    return cue_model.relative_pose(X_WC, X_WQ)


def cue_loss_events(times, valid, modes, throttle_pct):
    """Per logged step: how long the cue has been lost (s since the last valid estimate; 0
    while valid or before it was first seen) and the event that step starts, if any:
    ``cue_lost`` (the first invalid frame after a valid one, outside take-off and the
    committed landing), ``cue_reacquired``, ``climb`` (scanning with a climb: lost in the
    final approach); and the duration of each loss (to reacquisition, or to the end).
    Returns (lost_s, events, durations)."""
    lost_s, events, durations = [], [], []
    last_valid, losing, climbing = None, False, False
    for t, v, mode, throttle in zip(times, valid, modes, throttle_pct):
        event = ""
        if v > 0.5:
            if losing:
                event = "cue_reacquired"
                durations[-1] = float(t - last_valid)
            losing, last_valid = False, t
        elif last_valid is not None and not losing and mode not in ("takeoff", "landing"):
            losing, event = True, "cue_lost"
            durations.append(0.0)
        if losing:
            durations[-1] = float(t - last_valid)
        lost_s.append(0.0 if last_valid is None or v > 0.5 else float(t - last_valid))
        climb = mode == "scanning" and throttle > 0
        if climb and not climbing and not event:
            event = "climb"
        climbing = (climbing or climb) and losing  # one climb a loss
        events.append(event)
    return lost_s, events, durations


FALSE_POSE_M = 0.5  # an accepted estimate further than this from the truth is a false pose


def false_pose_count(rows, side_range_m: float = math.inf) -> tuple[int, int]:
    """(valid estimates, of them false) in log rows: a false pose is off by more than
    FALSE_POSE_M in the forward or vertical distance, or in the side distance within
    side_range_m of the cue (beyond it, controller.directional_range_m, the side is known to
    be unreliable and the flight modes do not use it)."""
    col = {c: LOG_COLUMNS.index(c) for c in ("est_valid", "est_fwd", "est_side", "est_vert",
                                             "true_fwd", "true_side", "true_vert")}
    valid = false = 0
    for r in rows:
        if r[col["est_valid"]] > 0.5:
            valid += 1
            off = [abs(r[col["est_fwd"]] - r[col["true_fwd"]]),
                   abs(r[col["est_vert"]] - r[col["true_vert"]])]
            if r[col["true_fwd"]] <= side_range_m:
                off.append(abs(r[col["est_side"]] - r[col["true_side"]]))
            false += bool(max(off) > FALSE_POSE_M)
    return int(valid), int(false)


def add_loss_columns(rows) -> dict:
    """Fills log rows' ``cue_lost_s`` and ``event`` columns (over the whole run, the final
    touchdown row included) and returns result.json's cue-loss fields: how many losses in
    flight, the longest (s), and how many climbs they caused."""
    col = {c: LOG_COLUMNS.index(c) for c in ("t", "est_valid", "mode", "cmd_throttle",
                                             "cue_lost_s", "event")}
    lost_s, events, durations = cue_loss_events(
        *([r[col[c]] for r in rows] for c in ("t", "est_valid", "mode", "cmd_throttle")))
    for r, lost, event in zip(rows, lost_s, events):
        r[col["cue_lost_s"]], r[col["event"]] = lost, event
    # A loss that ended with the cue found again (the last may run to the end).
    ended = durations[:events.count("cue_reacquired")]
    return {"cue_lost_events": events.count("cue_lost"),
            "max_cue_lost_s": max(durations, default=0.0),
            "climb_events": events.count("climb"),
            "reacquisitions": events.count("cue_reacquired"),
            "max_reacquire_s": max(ended, default=0.0)}


def log_rows(scenario, times, uav, platform, estimate, modes, command, kf=None
             ) -> list[list]:
    """The rows of log.csv (LOG_COLUMNS) from the logged histories; cue_lost_s and event
    are left for :func:`add_loss_columns`, which needs the whole run. kf: the
    relative-state filter's log (None: its columns NaN)."""
    rows = []
    empty = [math.nan] * KF_LOG_SIZE
    for k, t in enumerate(times):
        x, p, e, u = uav[:, k], platform[:, k], estimate[:, k], command[:, k]
        rel = relative_to_pad(x[:3], p)
        truth = true_cue_pose(scenario, x, p)
        mode = modes[k]
        rows.append([t, *x[:9], p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[8], p[9], *rel,
                     CuePoseVector(e).valid, *CuePoseVector(e).pose, CuePoseVector(e).filter_active,
                     *truth, mode, *u, 0.0, "",
                     *(empty if kf is None else kf[:, k])])
    return rows


def write_log(path: Path, rows) -> None:
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(LOG_COLUMNS)
        for row in rows:
            writer.writerow([v if isinstance(v, str) else f"{v:.6g}" for v in row])


def mode_segments(times, modes) -> list[dict]:
    """[{"mode", "start_s", "duration_s"}] from the per-step mode names."""
    segments = []
    for t, mode in zip(times, modes):
        if not segments or segments[-1]["mode"] != mode:
            segments.append({"mode": mode, "start_s": float(t), "duration_s": 0.0})
        segments[-1]["duration_s"] = float(t) - segments[-1]["start_s"]
    return segments


def _pose_seen(row) -> bool:
    """Whether a log row's tick had a pose: a frame the relative-state filter fused
    (kf_frame 1 or 2), or on the paper's chain a valid estimate."""
    frame = row[LOG_COLUMNS.index("kf_frame")]
    if math.isfinite(frame):
        return frame > 0.5
    return row[LOG_COLUMNS.index("est_valid")] > 0.5


def _pad_distance_m(row) -> float:
    """The UAV's centre from the pad centre (m)."""
    return math.sqrt(sum(row[LOG_COLUMNS.index(c)] ** 2
                         for c in ("rel_forward", "rel_side", "rel_up")))


def guidance_metrics(rows, within_m: float = 1.0) -> dict:
    """result.json's fields that compare guidances: ``detection_range_m``, the UAV's
    distance from the pad centre at the first tick with a pose (None: never), and
    ``final_metre_valid_share``, the share of the ticks within within_m of the pad centre
    (before touchdown: the last row is the touchdown's) that had a pose (None: never that
    near)."""
    first = next((r for r in rows if _pose_seen(r)), None)
    near = [r for r in rows[:-1] if _pad_distance_m(r) <= within_m]
    return {"detection_range_m": None if first is None else _pad_distance_m(first),
            "final_metre_valid_share": sum(map(_pose_seen, near)) / len(near) if near
            else None}


def final_approach_sign_changes(rows, fwd_setpoint_m: float, within_m: float = 1.5) -> int:
    """Sign changes of the true forward error (camera to cue minus setpoint) over the final
    approach: from the last entry inside within_m to the end. 0 or 1: no oscillation."""
    col = LOG_COLUMNS.index("true_fwd")
    errors = np.array([r[col] for r in rows]) - fwd_setpoint_m
    outside = np.nonzero(np.abs(errors) >= within_m)[0]
    tail = errors[outside[-1] + 1:] if len(outside) else errors
    signs = np.sign(tail[np.abs(tail) > 1e-3])
    return int(np.sum(signs[1:] != signs[:-1]))
