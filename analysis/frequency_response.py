"""Frequency-domain analysis of the landing loop, per axis, gain-schedule level and operating
point, validated against the full nonlinear diagram.

    python analysis/frequency_response.py --output DIR [--scenario FILE] [--set 'k: v' ...]
                                          [--step-m 0.2] [--no-validation]

Writes DIR/margins.json ({"loops": [...], "validation": [...]}), DIR/margins.md, and per axis
DIR/bode_<axis>.png and DIR/nyquist_<axis>.png (all levels and speeds overlaid), and
DIR/step_level<k>_<speed>mps.png for the validation. See drake_landing.loop.analysis for
the model (Drake Linearize of the plant + autopilot, zero-order hold, one frame of latency,
the estimator's FIR filter, the ScheduledPid of each level).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from drake_landing.common.settings import ConfigError
from drake_landing.loop import analysis as la
from drake_landing.loop import plots as loop_plots
from drake_landing.loop import steps as loop_steps
from drake_landing.scenario.loading import load_scenario, resolve_scenario_file

MIN_GAIN_MARGIN_DB = 6.0
MIN_PHASE_MARGIN_DEG = 45.0
STEP_TOLERANCE = 0.15  # relative, on overshoot and on the 90 % rise time


def _fmt(value, digits=2):
    return "-" if value is None else f"{value:.{digits}f}"


def meets_targets(entry: dict) -> bool:
    gm, pm = entry["gain_margin_db"], entry["phase_margin_deg"]
    return ((gm is None or gm >= MIN_GAIN_MARGIN_DB) and pm is not None
            and pm >= MIN_PHASE_MARGIN_DEG and entry["max_pole_magnitude"] < 1.0)


def validate(scenario, level: int, speed: float, step_m: float, output: Path) -> dict:
    """The linear closed loop's step against the full diagram's, same level and speed."""
    model = la.loop_model(scenario, "pitch", level, speed)
    t_nl, y_nl = loop_steps.nonlinear_forward_step(scenario, level, speed, step_m=step_m)
    t_lin, y_lin = loop_steps.linear_step(model, float(t_nl[-1]))
    lin, nl = loop_steps.step_metrics(t_lin, y_lin), loop_steps.step_metrics(t_nl, y_nl)

    def relative(a, b):
        return abs(a - b) / abs(b) if b else (0.0 if a == b else math.inf)

    overshoot_err = relative(nl.overshoot, lin.overshoot)
    rise_err = relative(nl.rise_time_s, lin.rise_time_s)
    loop_plots.save(loop_plots.step_figure(
        t_lin, y_lin, t_nl, y_nl, f"pitch level {level}, {speed:g} m/s, step {step_m} m"),
        output / f"step_level{level}_{speed:g}mps.png")
    return {"axis": "pitch", "level": level, "speed_mps": speed, "step_m": step_m,
            "linear_overshoot": lin.overshoot, "nonlinear_overshoot": nl.overshoot,
            "linear_rise_time_s": lin.rise_time_s, "nonlinear_rise_time_s": nl.rise_time_s,
            "overshoot_relative_error": overshoot_err, "rise_time_relative_error": rise_err,
            "within_tolerance": overshoot_err <= STEP_TOLERANCE and rise_err <= STEP_TOLERANCE}


def worst_case_rows(loops: list[dict]) -> list[str]:
    """Per axis, the worst margins over its levels and speeds (the loop-margins page's
    table): the smallest gain, phase and delay margins, the crossovers' range."""
    lines = ["| axis | levels | gain margin (dB) | phase margin (deg) | crossover (rad/s) | "
             "delay margin (s) |", "|---|---|---|---|---|---|"]

    def least(entries, key, digits):
        values = [e[key] for e in entries if e[key] is not None]
        return _fmt(min(values), digits) if values else "-"

    for axis in dict.fromkeys(e["axis"] for e in loops):
        mine = [e for e in loops if e["axis"] == axis]
        crossings = [e["gain_crossover_rad_s"] for e in mine
                     if e["gain_crossover_rad_s"] is not None]
        levels = ", ".join(str(v) for v in sorted({e["level"] for e in mine}))
        lines.append(f"| {axis} | {levels} | {least(mine, 'gain_margin_db', 1)} | "
                     f"{least(mine, 'phase_margin_deg', 1)} | {min(crossings):.2f}-"
                     f"{max(crossings):.2f} | {least(mine, 'delay_margin_s', 2)} |")
    return lines


def markdown(loops: list[dict], validation: list[dict], ramp: list[dict] = ()) -> str:
    lines = ["Worst case per axis over its levels and the speeds:", "",
             *worst_case_rows(loops), "",
             f"Loop margins (targets: gain >= {MIN_GAIN_MARGIN_DB:g} dB, phase >= "
             f"{MIN_PHASE_MARGIN_DEG:g} deg; '-' = no crossover); latency and filter included.",
             "", "| axis | level | speed (m/s) | kp / ki / kd | GM (dB) | PM (deg) | "
             "w_gc (rad/s) | w_pc (rad/s) | bandwidth (rad/s) | max pole | delay margin (s) "
             "| meets |", "|" + "---|" * 12]
    for e in loops:
        lines.append(
            f"| {e['axis']} | {e['level']} | {e['speed_mps']:g} | {e['kp']:g} / {e['ki']:g} / "
            f"{e['kd']:g} | {_fmt(e['gain_margin_db'], 1)} | {_fmt(e['phase_margin_deg'], 1)} | "
            f"{_fmt(e['gain_crossover_rad_s'])} | {_fmt(e['phase_crossover_rad_s'])} | "
            f"{_fmt(e['bandwidth_rad_s'])} | {e['max_pole_magnitude']:.3f} | "
            f"{_fmt(e['delay_margin_s'])} | {'yes' if meets_targets(e) else 'NO'} |")
    if validation:
        lines += ["", "Validation: forward-setpoint step, linear closed loop against the full "
                  f"diagram (keypoint camera); tolerance {STEP_TOLERANCE:.0%} on each.", "",
                  "| level | speed (m/s) | overshoot lin / diagram | 90 % rise (s) lin / "
                  "diagram | within |", "|---|---|---|---|---|"]
        for v in validation:
            lines.append(
                f"| {v['level']} | {v['speed_mps']:g} | {v['linear_overshoot']:.1%} / "
                f"{v['nonlinear_overshoot']:.1%} | {v['linear_rise_time_s']:.1f} / "
                f"{v['nonlinear_rise_time_s']:.1f} | "
                f"{'yes' if v['within_tolerance'] else 'NO'} |")
    if ramp:
        lines += ["", "Inside the closing-speed reference's ramp (|error| beyond "
                  "approach_start_m, the far approach): kp + kd x approach_gain_per_s; a "
                  "large-signal region, not held to the targets.", "",
                  "| axis | level | speed (m/s) | kp (effective) | GM (dB) | PM (deg) | "
                  "max pole |", "|---|---|---|---|---|---|---|"]
        for e in ramp:
            lines.append(f"| {e['axis']} | {e['level']} | {e['speed_mps']:g} | {e['kp']:g} | "
                         f"{_fmt(e['gain_margin_db'], 1)} | {_fmt(e['phase_margin_deg'], 1)} | "
                         f"{e['max_pole_magnitude']:.3f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--scenario", help="scenario YAML file or shipped name")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--step-m", type=float, default=0.2,
                        help="forward setpoint step of the validation (m)")
    parser.add_argument("--no-validation", action="store_true")
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(resolve_scenario_file(args.scenario), args.overrides)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not (0 < args.step_m <= 1.0):
        print("error: --step-m: must be in (0, 1] m (a small step)", file=sys.stderr)
        return 2
    args.output.mkdir(parents=True, exist_ok=True)
    models = la.analyse_loop(scenario)
    loops = [la.loop_margins(m) for m in models]
    for axis in la.AXES:
        mine = [m for m in models if m.axis == axis]
        loop_plots.save(loop_plots.bode_figure(mine, f"{axis} loop L(z), all levels"),
                        args.output / f"bode_{axis}.png")
        loop_plots.save(loop_plots.nyquist_figure(mine, f"{axis} loop L(z)"),
                        args.output / f"nyquist_{axis}.png")
    # The far approach's own loop (inside the closing-speed reference's ramp), for the record:
    # a large-signal region, not held to the targets.
    ramp_models = []
    if scenario.controller.approach_speed_mps > 0:
        ramp_scenario = loop_steps.approach_ramp_scenario(scenario)
        ramp_models = [m for m in la.analyse_loop(ramp_scenario) if m.axis in ("pitch", "roll")]
    ramp = [la.loop_margins(m) for m in ramp_models]
    validation = []
    if not args.no_validation:
        for speed in la.OPERATING_SPEEDS_MPS:
            for level in range(1, len(scenario.controller.pitch_levels) + 1):
                validation.append(validate(scenario, level, speed, args.step_m, args.output))
    (args.output / "margins.json").write_text(json.dumps(
        {"loops": loops, "validation": validation, "approach_ramp": ramp}, indent=2))
    table = markdown(loops, validation, ramp)
    (args.output / "margins.md").write_text(table)
    print(table)
    ok = all(meets_targets(e) for e in loops) and all(v["within_tolerance"]
                                                      for v in validation)
    print(f"{'all targets met' if ok else 'targets missed'}; wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
