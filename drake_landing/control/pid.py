"""Gain-scheduled discrete PID, pure (no Drake): one axis, one 0.1 s step at a time.

Per axis the state is ``[integral (%), previous error, level, previous output (%),
initialized, previous scale, transfer offset (%)]``. Each step:

- the level is chosen from |error| against the switching distances, far to near, with a
  small hysteresis band so that noise at a boundary does not chatter between levels;
- ``derivative = (error - previous error) / T`` (zero on the first step, or after the cue was
  lost);
- **bumpless switching**: on a level change (or a change of the output scale) a transfer
  offset is set so that the new level's output equals the previous output; the offset then
  decays with time constant ``bleed_s``, so the new gains take over smoothly (at most
  ``1 - exp(-T / bleed_s)`` of the offset per step) and no bias is left behind. While the
  mode selector overrides the axis there is no offset: the law takes over as it stands when
  the override ends;
- **anti-windup**: the integral accumulates only while the error is nearly steady
  (``|de/dt| < integration_rate``), so an approach does not wind it up either way; it does
  not grow while the output is saturated in the direction of the error, nor while the axis
  is overridden (but for unwinding towards the flown command under a cap, such as the
  collision mode's, when the error asks for less than the law gives); and it is clamped to
  +-``integral_limit``;
- the output is clipped to [-100, 100] %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_landing.common.named_vector import named_vector
from drake_landing.common.numeric import clip

# One axis's state: the integral, the last error, the gain level, the last output (%),
# whether it has stepped, the output scale it stepped with and the bumpless offset.
AxisState = named_vector("AxisState", ["integral", "previous_error", "level", "output_pct",
                                       "initialized", "scale", "offset"])
AXIS_STATE_SIZE = AxisState.size


@dataclass(frozen=True)
class Gains:
    """One level's gains: % per m (per rad), % per m s, % per m/s."""
    kp: float
    ki: float
    kd: float


@dataclass(frozen=True)
class AxisSchedule:
    """levels[0] is the farthest; switch_at[i] is the ``|error|`` below which level i + 1 takes
    over from level i (so len(switch_at) == len(levels) - 1, decreasing)."""

    levels: tuple[Gains, ...]
    switch_at: tuple[float, ...]
    hysteresis: float = 0.05  # fraction of the switching value
    integral_limit: float = 100.0
    bleed_s: float = 1.0
    integration_rate: float = 0.3  # |de/dt| below which the integral accumulates

    def __post_init__(self):
        if len(self.switch_at) != len(self.levels) - 1:
            raise ValueError("need one switching value between each pair of levels")
        if any(a <= b for a, b in zip(self.switch_at, self.switch_at[1:])):
            raise ValueError("switching values must decrease from far to near")


def initial_axis_state() -> np.ndarray:
    """An axis's state before its first step."""
    return np.zeros(AXIS_STATE_SIZE)


def select_level(schedule: AxisSchedule, magnitude: float, previous: int | None) -> int:
    """Level for ``|error|`` = magnitude; with hysteresis around each switch relative to the
    previous level."""
    level = 0
    for i, s in enumerate(schedule.switch_at):
        band = schedule.hysteresis * s
        threshold = s
        if previous is not None:
            # Moving inwards past switch i needs magnitude < s - band if we were outside it,
            # moving outwards needs magnitude > s + band if we were inside it.
            threshold = s - band if previous <= i else s + band
        if magnitude < threshold:
            level = i + 1
    return level


def pid_law(gains: Gains, error: float, integral: float, derivative: float,
            offset: float = 0.0, scale: float = 1.0, feedforward: float = 0.0) -> float:
    """The law's output (%) before clipping: one level's P, I and D terms, the bumpless
    transfer offset, the output scale and the feedforward. The loop analysis linearizes
    this same function."""
    return (gains.kp * error + integral + gains.kd * derivative + offset) * scale + feedforward


def integrated(gains: Gains, integral: float, error: float, dt: float) -> float:
    """The integral after one step of error (no anti-windup: :func:`pid_step` decides)."""
    return integral + gains.ki * error * dt


@dataclass
class PidStep:
    """One step's output and its terms (for the diagnostics port)."""
    output: float  # % (clipped)
    level: int
    p: float
    i: float
    d: float
    offset: float


def pid_step(schedule: AxisSchedule, state: np.ndarray, error: float, dt: float,
             applied: float | None = None, scale: float = 1.0,
             fresh: bool = False, feedforward: float = 0.0,
             derivative: float | None = None, capped: bool = False
             ) -> tuple[np.ndarray, PidStep]:
    """One step. applied: the command the mode selector flew instead of the PID's over the
    last step (None: the PID's own output was flown); then the integral holds. scale
    multiplies the output (the yaw schedule's level-1 slow-down). fresh: the previous error
    is stale (the cue was lost in between): no derivative kick. feedforward (%) is added to
    the scaled law before the output is clipped. derivative: the error's rate from elsewhere
    (a complementary estimate); None: the difference of the last two errors. capped: the
    override was a cap on this law's command (the collision mode's), not a replacement."""
    s = AxisState.read(state)
    first = s.initialized == 0
    previous_level = None if first else int(s.level)
    level = select_level(schedule, abs(error), previous_level)
    g = schedule.levels[level]
    if first or fresh:
        d = 0.0
    elif derivative is not None:
        d = float(derivative)
    else:
        d = (error - s.previous_error) / dt
    integral, offset = s.integral, s.offset
    u_prev = s.output_pct
    overridden = applied is not None and not first
    if not first:
        offset *= math.exp(-dt / schedule.bleed_s)
        # Overridden towards the error's side (the selector flew less than this law when the
        # error asks for less: the collision mode's cap), the integral may still unwind:
        # held, a wound-up integral pushes past the cap again the moment it lifts.
        unwinding = overridden and capped and (applied - u_prev) * error > 0
        if g.ki > 0 and (not overridden or unwinding) and abs(d) < schedule.integration_rate:
            # Integrate only while the error is nearly steady (tracking with an offset, what
            # integral action is for), not while it sweeps through an approach.
            candidate = integrated(g, integral, error, dt)
            u_candidate = pid_law(g, error, candidate, d, offset, scale, feedforward)
            saturating = abs(u_candidate) >= 100.0 and np.sign(u_candidate) == np.sign(error)
            if not saturating:
                integral = candidate
        integral = clip(integral, -schedule.integral_limit, schedule.integral_limit)
        rescaled = abs(scale - s.scale) > 1e-12
        if overridden:
            # The law takes over as it stands when the override ends (tracking the flown
            # command instead carried derivative spikes of the override into the offset).
            offset = 0.0
        elif scale > 0 and (level != previous_level or rescaled):
            # Bumpless: this step's output equals the previous one.
            offset = (u_prev - feedforward) / scale - (g.kp * error + integral + g.kd * d)
    raw = pid_law(g, error, integral, d, offset, scale, feedforward)
    out = clip(raw, -100.0, 100.0)
    new = AxisState.make(integral=integral, previous_error=error, level=level, output_pct=out,
                         initialized=1.0, scale=scale, offset=offset)
    return new, PidStep(output=out, level=level, p=g.kp * error * scale, i=integral * scale,
                      d=g.kd * d * scale, offset=offset * scale)
