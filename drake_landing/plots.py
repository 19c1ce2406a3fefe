"""The paper's figures from a run's log.csv: top and side views of the trajectories, and
each relative distance with its command (the Case 1-4 figures). Compute-free: reads the log."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from .config import Scenario
from .flight_modes import forward_setpoint_m, vertical_setpoint_m


def read_log(path: Path) -> dict[str, np.ndarray]:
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


def write_figures(log_path: Path, out_dir: Path, scenario: Scenario) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = read_log(log_path)
    t = log["t"]
    written = []

    fig, ax = plt.subplots(figsize=(7, 5))
    ax.plot(log["uav_x"], log["uav_y"], "b-", label="UAV")
    ax.plot(log["platform_x"], log["platform_y"], "r--", label="platform (pad centre)")
    ax.plot(log["uav_x"][-1], log["uav_y"][-1], "bo")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Trajectories, top view")
    ax.axis("equal")
    ax.grid(True, alpha=0.3)
    ax.legend()
    written.append(out_dir / "trajectory_top.png")
    fig.savefig(written[-1], dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(log["uav_x"], log["uav_z"], "b-", label="UAV")
    ax.plot(log["platform_x"], log["platform_z"], "r--", label="pad surface")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title("Trajectories, side view")
    ax.grid(True, alpha=0.3)
    ax.legend()
    written.append(out_dir / "trajectory_side.png")
    fig.savefig(written[-1], dpi=100)
    plt.close(fig)

    panels = [("forward relative distance (m)", log["true_fwd"] - forward_setpoint_m(scenario),
               log["est_fwd"] - forward_setpoint_m(scenario), 1.0, "cmd_pitch", "pitch (%)"),
              ("sideward relative distance (m)", log["true_side"], log["est_side"], 1.0,
               "cmd_roll", "roll (%)"),
              ("vertical relative distance (m)", log["true_vert"] - vertical_setpoint_m(scenario),
               log["est_vert"] - vertical_setpoint_m(scenario), 1.0, "cmd_throttle",
               "throttle (%)"),
              ("relative yaw (deg)", log["true_yaw"], log["est_yaw"], 180 / math.pi, "cmd_yaw",
               "yaw (%)")]
    fig, axes = plt.subplots(4, 1, figsize=(8, 11), sharex=True)
    valid = log["est_valid"] > 0.5
    for ax, (name, truth, est, scale, cmd, cmd_name) in zip(axes, panels):
        ax.plot(t, truth * scale, "b-", label="truth (from the setpoint)")
        ax.plot(t[valid], est[valid] * scale, "c.", ms=2, label="estimate")
        ax.set_ylabel(name, color="b")
        ax.grid(True, alpha=0.3)
        twin = ax.twinx()
        twin.plot(t, log[cmd], "r-", lw=1)
        twin.set_ylabel(cmd_name, color="r")
        twin.set_ylim(-105, 105)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    written.append(out_dir / "relative_distances.png")
    fig.savefig(written[-1], dpi=100)
    plt.close(fig)
    return written
