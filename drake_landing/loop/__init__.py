"""Loop: the outer loop in the frequency domain. ``analysis`` (per axis, gain level and
speed: Drake's ``Linearize`` of the plant and autopilot, the zero-order hold, one frame of
latency, the estimator's filter and the PID as python-control systems; margins, poles),
``steps`` (linear against nonlinear step responses) and ``plots`` (Bode, Nyquist, steps:
drawing apart from computing).

May import: drake_landing.sim, drake_landing.scenario, and the blocks below them.
"""
