"""The flight's setting: which inner loop flies the UAV (the scenario's ``inner_loop``)."""

from __future__ import annotations

from drake_landing.common.settings import ConfigError

INNER_LOOP_KINDS = ("auto", "compiled", "continuous")
# What the compiled kernel integrates with: Drake's fixed-step runge_kutta3.
COMPILED_SCHEME = "runge_kutta3"


def compiled_supports(simulator) -> bool:
    """Whether the compiled kernel integrates as this SimulatorConfig asks: fixed steps
    (no error control) of Drake's runge_kutta3."""
    return simulator.integration_scheme == COMPILED_SCHEME and not simulator.use_error_control


def resolve_inner_loop(inner_loop: str, simulator) -> str:
    """``compiled`` or ``continuous`` for a scenario's ``inner_loop`` and ``simulator``:
    ``auto`` is compiled unless the simulator section asks for what only Drake's
    integrator does (error control, another scheme). Raises ConfigError for a compiled
    inner loop the simulator section contradicts."""
    if inner_loop not in INNER_LOOP_KINDS:
        raise ConfigError("inner_loop", f"must be one of {', '.join(INNER_LOOP_KINDS)} "
                          f"(got {inner_loop!r})")
    if inner_loop == "auto":
        return "compiled" if compiled_supports(simulator) else "continuous"
    if inner_loop == "compiled" and not compiled_supports(simulator):
        raise ConfigError("inner_loop", "compiled steps fixed runge_kutta3 steps of "
                          "simulator.max_step_size: it needs simulator.integration_scheme "
                          "runge_kutta3 and simulator.use_error_control false (or "
                          "inner_loop: continuous)")
    return inner_loop
