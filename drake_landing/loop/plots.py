"""Bode and Nyquist figures of drake_landing.loop.analysis models (plotting only: the
frequency responses come from the models)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from drake_landing.loop.analysis import LoopModel

_SPEED_STYLES = ("-", "--", "-.", ":")
_LEVEL_COLOURS = ("tab:red", "tab:blue", "tab:green")


def bode_figure(models: list[LoopModel], title: str = ""):
    """python-control's Bode plot of L(e^(j w T)) for each model (its exact frequency
    response as FRD data): levels by colour, operating speeds by line style."""
    import control
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True, squeeze=False)
    speeds = sorted({m.speed_mps for m in models})
    for m in models:
        omega = m.frequency_grid(2000)
        data = control.frd(m.loop_response(omega), omega, dt=m.period_s,
                           name=f"{m.axis}{m.level}")
        control.bode_plot(
            data, ax=axes, dB=True, deg=True, wrap_phase=False,
            color=_LEVEL_COLOURS[(m.level - 1) % len(_LEVEL_COLOURS)],
            linestyle=_SPEED_STYLES[speeds.index(m.speed_mps) % len(_SPEED_STYLES)],
            label=f"level {m.level}, {m.speed_mps:g} m/s", title=title)
    axes[0, 0].axhline(0.0, color="k", lw=0.8)
    axes[1, 0].axhline(-180.0, color="k", lw=0.8)
    axes[0, 0].set_ylim(-60, 60)
    fig.tight_layout()
    return fig


def nyquist_figure(models: list[LoopModel], title: str = ""):
    """L(e^(j w T)) in the complex plane near -1, with the unit circle."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 6))
    speeds = sorted({m.speed_mps for m in models})
    for m in models:
        response = m.loop_response(m.frequency_grid(4000))
        style = _SPEED_STYLES[speeds.index(m.speed_mps) % len(_SPEED_STYLES)]
        colour = _LEVEL_COLOURS[(m.level - 1) % len(_LEVEL_COLOURS)]
        ax.plot(response.real, response.imag, style, color=colour, lw=1.0,
                label=f"level {m.level}, {m.speed_mps:g} m/s")
    circle = np.exp(1j * np.linspace(0, 2 * np.pi, 200))
    ax.plot(circle.real, circle.imag, color="grey", lw=0.8)
    ax.plot([-1], [0], "k+", ms=12)
    ax.set_xlim(-3, 1)
    ax.set_ylim(-2, 2)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("Re L")
    ax.set_ylabel("Im L")
    ax.set_title(title)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def step_figure(t_linear, y_linear, t_nonlinear, y_nonlinear, title: str = ""):
    """The linear and the simulated step responses on one axis."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t_linear, y_linear, "k-", label="linear closed loop")
    ax.plot(t_nonlinear, y_nonlinear, "r--", label="full diagram (keypoint camera)")
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.axhline(0.9, color="grey", lw=0.5, ls=":")
    ax.set_xlabel("time from the setpoint step (s)")
    ax.set_ylabel("forward distance change / step")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def save(fig, path: Path) -> Path:
    """Saves a figure as a PNG and closes it."""
    import matplotlib.pyplot as plt
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
