"""The paper's figures from a run's log.csv: top and side views of the trajectories, each
relative distance with its command (the Case 1-4 figures), and the mode timeline.
Compute-free: each ``*_figure`` takes a log from :func:`read_log` and returns a matplotlib
Figure (no pyplot, so no backend is chosen for the caller)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from drake_landing.control.flight_modes import forward_setpoint_m, vertical_setpoint_m
from drake_landing.scenario.schema import Scenario


def read_log(path: Path) -> dict[str, np.ndarray]:
    """A run's log.csv as columns: floats where they parse, strings (mode) otherwise."""
    with Path(path).open() as f:
        reader = csv.DictReader(f)
        rows = list(reader)
    columns = {}
    for name in rows[0]:
        values = [r[name] for r in rows]
        try:
            columns[name] = np.array([float(v) for v in values])
        except ValueError:
            columns[name] = np.array(values)
    return columns


MODE_COLOURS = {"takeoff": "tab:gray", "scanning": "tab:orange", "tracking": "tab:blue",
                "directional": "tab:cyan", "collision": "tab:red", "landing": "tab:green"}


def _figure(figsize):
    # A bare Figure, not pyplot's: no backend is selected, so this works headless and in a
    # notebook alike (IPython displays a Figure object inline).
    from matplotlib.figure import Figure
    return Figure(figsize=figsize)


def trajectory_top_figure(log: dict):
    """Top view of the UAV's and the pad centre's paths (the paper's Case figures)."""
    fig = _figure((7, 5))
    ax = fig.subplots()
    ax.plot(log["uav_x"], log["uav_y"], "b-", label="UAV")
    ax.plot(log["platform_x"], log["platform_y"], "r--", label="platform (pad centre)")
    ax.plot(log["uav_x"][-1], log["uav_y"][-1], "bo")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Trajectories, top view")
    ax.axis("equal")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def trajectory_side_figure(log: dict):
    """Side view (x, z) of the UAV's path and the pad surface."""
    fig = _figure((7, 4))
    ax = fig.subplots()
    ax.plot(log["uav_x"], log["uav_z"], "b-", label="UAV")
    ax.plot(log["platform_x"], log["platform_z"], "r--", label="pad surface")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title("Trajectories, side view")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def relative_distances_figure(log: dict, scenario: Scenario):
    """Each relative distance (truth and estimate, from its setpoint) with its command."""
    t = log["t"]
    fwd0, vert0 = forward_setpoint_m(scenario), vertical_setpoint_m(scenario)
    panels = [("forward relative distance (m)", log["true_fwd"] - fwd0, log["est_fwd"] - fwd0,
               1.0, "cmd_pitch", "pitch (%)"),
              ("sideward relative distance (m)", log["true_side"], log["est_side"], 1.0,
               "cmd_roll", "roll (%)"),
              ("vertical relative distance (m)", log["true_vert"] - vert0,
               log["est_vert"] - vert0, 1.0, "cmd_throttle", "throttle (%)"),
              ("relative yaw (deg)", log["true_yaw"], log["est_yaw"], 180 / math.pi, "cmd_yaw",
               "yaw (%)")]
    fig = _figure((8, 11))
    axes = fig.subplots(4, 1, sharex=True)
    valid = log["est_valid"] > 0.5
    for ax, (name, truth, est, scale, cmd, cmd_name) in zip(axes, panels):
        ax.plot(t, truth * scale, "b-", label="truth (from the setpoint)")
        ax.plot(t[valid], est[valid] * scale, "c.", ms=2, label="estimate")
        ax.set_ylabel(name, color="b")
        ax.grid(True, alpha=0.3)
        twin = ax.twinx()
        twin.xaxis.set_visible(False)  # ax's x-axis, drawn once (its ticks cost the most)
        twin.plot(t, log[cmd], "r-", lw=1)
        twin.set_ylabel(cmd_name, color="r")
        twin.set_ylim(-105, 105)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    # tight_layout's margins for this figure, set directly: computing them drew every
    # axis once more (a third of the run's figures' time).
    fig.subplots_adjust(left=0.11, right=0.895, bottom=0.053, top=0.985, hspace=0.086)
    return fig


def mode_timeline_figure(logs: dict[str, dict]):
    """One row of coloured mode segments per run (name -> log), against time."""
    fig = _figure((9, 0.6 + 0.5 * len(logs)))
    ax = fig.subplots()
    for row, log in enumerate(logs.values()):
        t, modes = log["t"], log["mode"]
        start = 0
        for k in range(1, len(t) + 1):
            if k == len(t) or modes[k] != modes[start]:
                end = t[k] if k < len(t) else t[-1] + (t[1] - t[0] if len(t) > 1 else 0.1)
                ax.barh(row, end - t[start], left=t[start], height=0.6,
                        color=MODE_COLOURS.get(str(modes[start]), "k"))
                start = k
    ax.set_yticks(range(len(logs)), list(logs))
    ax.invert_yaxis()
    ax.set_xlabel("time (s)")
    from matplotlib.patches import Patch
    ax.legend(handles=[Patch(color=c, label=m) for m, c in MODE_COLOURS.items()],
              ncol=6, fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    fig.tight_layout()
    return fig


def deck_motion_figure(t, heave_m, roll_rad, pitch_rad, vz_mps, touchdown_t_s=None,
                       limits_deg=None, title: str = "Deck motion at the pad"):
    """Time histories of the pad's heave (about its mean), its vertical speed and the deck's
    roll and pitch (a ship's), with the touchdown instant and the attitude limits marked."""
    fig = _figure((8, 6))
    axes = fig.subplots(3, 1, sharex=True)
    t = np.asarray(t)
    axes[0].plot(t, np.asarray(heave_m) - np.mean(heave_m), "b-", label="heave (m)")
    axes[0].set_ylabel("heave (m)")
    axes[1].plot(t, vz_mps, "g-")
    axes[1].set_ylabel("vertical speed (m/s)")
    axes[2].plot(t, np.degrees(roll_rad), "r-", label="roll")
    axes[2].plot(t, np.degrees(pitch_rad), "k-", label="pitch")
    axes[2].set_ylabel("attitude (deg)")
    axes[2].set_xlabel("time (s)")
    if limits_deg is not None:
        roll_limit, pitch_limit = limits_deg
        for sign in (1, -1):
            axes[2].axhline(sign * roll_limit, color="r", ls=":", lw=0.8)
            axes[2].axhline(sign * pitch_limit, color="k", ls=":", lw=0.8)
    axes[2].legend(fontsize=8, loc="upper right")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if touchdown_t_s is not None:
            ax.axvline(touchdown_t_s, color="m", ls="--", lw=1)
    axes[0].set_title(title)
    fig.tight_layout()
    return fig


def touchdown_figure(rows: dict, title: str):
    """Foot loads, the UAV's slide on the deck and the deck's motion against time from
    first contact (touchdown.csv's columns)."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    t = rows["t_s"]
    for name in ("front_left", "front_right", "rear_left", "rear_right"):
        axes[0].plot(t, rows[f"foot_load_{name}_n"], lw=1, label=name.replace("_", " "))
    axes[0].set_ylabel("foot load (N)")
    axes[0].legend(fontsize=7, ncol=4)
    for key, label in (("forward_on_deck_m", "forward"), ("side_on_deck_m", "side")):
        axes[1].plot(t, 100 * (rows[key] - rows[key][0]), lw=1, label=label)
    axes[1].set_ylabel("slide on the deck (cm)")
    axes[1].legend(fontsize=7)
    axes[2].plot(t, rows["deck_roll_deg"], lw=1, label="roll (deg)")
    axes[2].plot(t, rows["deck_pitch_deg"], lw=1, label="pitch (deg)")
    axes[2].plot(t, 100 * (rows["deck_z_m"] - rows["deck_z_m"][0]), lw=1,
                 label="heave (cm)")
    axes[2].set_ylabel("deck")
    axes[2].set_xlabel("time from first contact (s)")
    axes[2].legend(fontsize=7, ncol=3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def write_figures(log_path: Path, out_dir: Path, scenario: Scenario) -> list[Path]:
    """trajectory_top.png, trajectory_side.png and relative_distances.png in out_dir,
    deck_motion.png for a ship and touchdown.png where touchdown.csv is beside the log."""
    log = read_log(log_path)
    written = []
    figures = [("trajectory_top.png", trajectory_top_figure(log)),
               ("trajectory_side.png", trajectory_side_figure(log)),
               ("relative_distances.png", relative_distances_figure(log, scenario))]
    if scenario.platform.kind == "ship":
        figures.append(("deck_motion.png", deck_motion_figure(
            log["t"], log["platform_z"], log["platform_roll"], log["platform_pitch"],
            log["platform_vz"], touchdown_t_s=log["t"][-1],
            limits_deg=(scenario.landing.max_deck_roll_deg,
                        scenario.landing.max_deck_pitch_deg),
            title=f"Deck motion at the pad: sea state {scenario.platform.sea_state}, "
                  f"{scenario.platform.speed_mps:g} m/s (touchdown dashed)")))
    touchdown_csv = Path(log_path).parent / "touchdown.csv"
    if touchdown_csv.is_file():
        rows = np.genfromtxt(touchdown_csv, delimiter=",", names=True, ndmin=1)
        if rows.size > 1:
            figures.append(("touchdown.png", touchdown_figure(
                {k: rows[k] for k in rows.dtype.names}, "Touchdown on the deck")))
    for name, fig in figures:
        written.append(out_dir / name)
        fig.savefig(written[-1], dpi=100)
    return written


def _draw_frame(ax, rgb, corners=None, text: str | None = None) -> None:
    ax.imshow(rgb)
    if corners is not None:
        ax.plot(corners[:, 0], corners[:, 1], "-", color="yellow", lw=0.8)
        ax.plot(corners[:, 0], corners[:, 1], "o", mfc="none", mec="red", ms=6, mew=1.2)
        ax.text(corners[0, 0], corners[0, 1] - 8, "0", color="red", fontsize=8)
    if text:
        ax.set_title(text, fontsize=9)
    ax.set_axis_off()


def camera_frame_figure(rgb: np.ndarray, corners: np.ndarray | None = None,
                        text: str | None = None, zoom_px: float | None = None):
    """A camera image with the 9 detected corners (in the estimator's fixed order, index 0
    marked) and an optional title; zoom_px: also a panel of that half-width around them."""
    zoomed = zoom_px is not None and corners is not None
    fig = _figure((12, 4.2) if zoomed else (8, 4.8))
    axes = fig.subplots(1, 2, width_ratios=[2, 1]) if zoomed else [fig.subplots()]
    _draw_frame(axes[0], rgb, corners, text)
    if zoomed:
        _draw_frame(axes[1], rgb, corners, "detected corners (zoom)")
        u, v = corners.mean(axis=0)
        axes[1].set_xlim(u - zoom_px, u + zoom_px)
        axes[1].set_ylim(v + zoom_px, v - zoom_px)
    fig.tight_layout()
    return fig


def overview_figure(rgb: np.ndarray, corners: np.ndarray | None, log: dict, frame_t_s: float):
    """The README's picture: a rendered camera frame with its detected corners beside the
    top view of the UAV's and the pad's paths (the frame's instant marked)."""
    fig = _figure((13, 4.3))
    ax_img, ax_top = fig.subplots(1, 2, width_ratios=[1.6, 1])
    _draw_frame(ax_img, rgb, corners, f"camera at t = {frame_t_s:g} s, detected corners")
    ax_top.plot(log["uav_x"], log["uav_y"], "b-", label="UAV")
    ax_top.plot(log["platform_x"], log["platform_y"], "r--", label="pad centre")
    k = int(np.argmin(np.abs(log["t"] - frame_t_s)))
    ax_top.plot(log["uav_x"][k], log["uav_y"][k], "bs", ms=6, label=f"UAV at {frame_t_s:g} s")
    ax_top.plot(log["uav_x"][-1], log["uav_y"][-1], "bo", label="touchdown")
    ax_top.set_xlabel("x (m)")
    ax_top.set_ylabel("y (m)")
    ax_top.set_title("top view", fontsize=9)
    ax_top.axis("equal")
    ax_top.grid(True, alpha=0.3)
    ax_top.legend(fontsize=7)
    fig.tight_layout()
    return fig
