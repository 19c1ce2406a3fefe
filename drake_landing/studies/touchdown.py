"""The touchdown studies' parts (``analysis/touchdown.py`` runs them): real first contacts
from flown landings, the contact solver's convergence on them, and the two judges'
disagreements."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from drake_landing.monitor.settings import LandingConfig
from drake_landing.scenario.schema import Scenario
from drake_landing.touchdown.phase import TouchdownRecord, TouchdownStart, simulate_touchdown


def flown_start(scenario: Scenario) -> tuple[TouchdownStart | None, dict]:
    """One landing flown to first contact (geometric judge): the touchdown's start (None
    without a touchdown on the pad or deck) and the result."""
    from drake_landing.sim.diagram import build_landing_diagram
    from drake_landing.sim.run import collect_result, touchdown_start
    from drake_landing.sim.simulator import make_simulator
    scenario = dataclasses.replace(
        scenario, landing=dataclasses.replace(scenario.landing, judge="geometric"))
    landing = build_landing_diagram(scenario)
    simulator = make_simulator(landing, scenario)
    simulator.Initialize()
    status = simulator.AdvanceTo(scenario.duration_s)
    terminated = status.reason() == status.ReturnReason.kReachedTerminationCondition
    context = simulator.get_context()
    result, _ = collect_result(landing, context, scenario, terminated, 0.0)
    if result["touchdown_surface"] not in ("pad", "deck"):
        return None, result
    return touchdown_start(landing, context, scenario), result


def synthetic_start(scenario: Scenario, t_contact_s: float, descent_mps: float = 0.5,
                    forward_m: float = 0.0, thrust_fraction: float = 0.9) -> TouchdownStart:
    """A touchdown start not flown: the UAV level over the pad (forward_m ahead of its
    centre) at t_contact_s, its feet 0.5 mm into it, moving with the deck and sinking at
    descent_mps, its rotors at thrust_fraction of hover, in still air."""
    from drake_landing.monitor.landing_monitor import TouchdownGeometry
    from drake_landing.touchdown.phase import model_key
    from drake_landing.vehicle.dynamics import InnerLoop
    from drake_landing.world.platform_path import PlatformPath
    path = PlatformPath(scenario.platform, t_contact_s + 10.0, scenario.seed)
    deck = path.state(t_contact_s)
    x = np.zeros(12)
    x[0] = deck[0] + forward_m * math.cos(deck[3])
    x[1] = deck[1] + forward_m * math.sin(deck[3])
    x[2] = deck[2] + scenario.uav.body_size_m[2] / 2 - 0.0005
    x[5] = deck[3]
    x[6:9] = deck[4:7]
    x[8] -= descent_mps
    hover = scenario.uav.mass_kg * 9.81 / 4
    return TouchdownStart(
        key=model_key(scenario, TouchdownGeometry.from_scenario(scenario)),
        inner_loop=InnerLoop.from_params(scenario.uav, scenario.autopilot),
        uav=scenario.uav, path=path, t_contact=t_contact_s, x_contact=x,
        thrusts_n=np.full(4, thrust_fraction * hover), air_velocity_mps=np.zeros(3))


def braking_vehicle(accel_mps2: float, t_brake_s: float, lock: bool = False) -> Scenario:
    """The default scenario's vehicle at 5 m/s, braking to a stop at accel_mps2 from
    t_brake_s (the deck lock on or off)."""
    s = Scenario()
    s.platform.speed_mps, s.platform.accel_mps2 = 5.0, 2.0
    s.platform.speed_step_time_s = t_brake_s
    s.platform.speed_step_accel_mps2 = accel_mps2
    s.landing.deck_lock = lock
    return s


def with_solver(start: TouchdownStart, time_step_s: float, approximation: str
                ) -> TouchdownStart:
    """The same start in the touchdown model of another time step and contact
    approximation."""
    key = dataclasses.replace(start.key, time_step_s=time_step_s,
                              approximation=approximation)
    return dataclasses.replace(start, key=key)


def convergence(starts: list[TouchdownStart], landing: LandingConfig,
                time_steps_s: list[float], approximations: list[str],
                reference_step_s: float) -> dict:
    """For each contact approximation, its touchdowns of the starts at each time step
    against its own at reference_step_s: how many outcomes differ, and the slide, time to
    rest and peak foot load differences (median and max)."""
    rows, outcomes = [], {}
    for approximation in approximations:
        ref = [simulate_touchdown(with_solver(s, reference_step_s, approximation), landing)
               for s in starts]
        outcomes[approximation] = _counts([r.outcome for r in ref])
        for dt in time_steps_s:
            records = [simulate_touchdown(with_solver(s, dt, approximation), landing)
                       for s in starts]
            rows.append(_compare((dt, approximation), records, ref))
    return {"reference_step_s": reference_step_s, "touchdowns": len(starts),
            "solvers": rows, "reference_outcomes": outcomes}


def _compare(solver, records: list[TouchdownRecord], ref: list[TouchdownRecord]) -> dict:
    def diffs(get):
        d = [abs(get(a) - get(b)) for a, b in zip(records, ref)
             if get(a) is not None and get(b) is not None]
        return {"median": float(np.median(d)) if d else None,
                "max": float(np.max(d)) if d else None}

    return {"time_step_s": solver[0], "approximation": solver[1],
            "outcomes_differing": sum(a.outcome != b.outcome for a, b in zip(records, ref)),
            "slide_m": diffs(lambda r: r.slide_m),
            "time_to_rest_s": diffs(lambda r: r.time_to_rest_s),
            "peak_foot_load_n": diffs(lambda r: r.peak_foot_load_n),
            "peak_foot_load_rel": _relative_diffs([r.peak_foot_load_n for r in records],
                                                  [r.peak_foot_load_n for r in ref]),
            "steps_mean": float(np.mean([r.duration_s / solver[0] for r in records]))}


def _relative_diffs(values, reference) -> dict:
    d = [abs(a - b) / b for a, b in zip(values, reference) if b > 0]
    return {"median": float(np.median(d)) if d else None,
            "max": float(np.max(d)) if d else None}


def _counts(values) -> dict:
    out: dict = {}
    for v in values:
        out[v] = out.get(v, 0) + 1
    return out


def disagreements(rows: list[dict]) -> dict:
    """The runs the two judges call differently, counted by (geometric, physics) verdict and
    physics outcome; each judge's safe count and the runs by outcome."""
    cases = [r for r in rows if bool(r.get("safe_touchdown")) != bool(
        r.get("safe_touchdown_geometric"))]
    table: dict = {}
    for r in cases:
        key = (f"geometric {'safe' if r.get('safe_touchdown_geometric') else 'unsafe'}, "
               f"physics {'safe' if r.get('safe_touchdown') else 'unsafe'}: "
               f"{r.get('touchdown_outcome')}")
        table[key] = table.get(key, 0) + 1
    return {"runs": len(rows), "disagree": len(cases), "by_kind": table,
            "physics_safe": sum(bool(r.get("safe_touchdown")) for r in rows),
            "geometric_safe": sum(bool(r.get("safe_touchdown_geometric")) for r in rows),
            "outcomes": _counts([r.get("touchdown_outcome") or "none" for r in rows])}


def finite(value) -> float | None:
    """None for a missing or non-finite number (JSON's null)."""
    return None if value is None or not math.isfinite(value) else float(value)


def judges_markdown(groups: dict[str, list[dict]]) -> str:
    """A table of the two judges' safe-touchdown counts per group of runs (runs.csv rows),
    then one of the runs they call differently, by verdict and physics outcome."""
    lines = ["| | runs | landed | safe (physics) | safe (geometric) | called differently |",
             "|---|---|---|---|---|---|"]
    kinds: dict = {}
    for label, rows in groups.items():
        d = disagreements(rows)
        landed = sum(bool(r.get("landed")) for r in rows)
        lines.append(f"| {label} | {d['runs']} | {landed} | {d['physics_safe']} | "
                     f"{d['geometric_safe']} | {d['disagree']} |")
        for kind, n in d["by_kind"].items():
            kinds[kind] = kinds.get(kind, 0) + n
    lines += ["", "| the geometric judge, the physics judge: outcome | landings |",
              "|---|---|"]
    lines += [f"| {kind} | {n} |" for kind, n in sorted(kinds.items())] or ["| none | 0 |"]
    return "\n".join(lines) + "\n"
