"""Search PID gains of one axis level for the widest loop that keeps the margins targets
(gain margin >= 6 dB, phase margin >= 45 deg by default) at every operating speed, with the
latency and the filter in the loop (drake_landing.loop.analysis).

    python analysis/tune_gains.py --axis pitch --level 2 [--set KEY: VALUE ...]

Prints the candidates that meet the targets, best (highest worst-case gain crossover) first.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools

import numpy as np

from drake_landing.common.settings import ConfigError
from drake_landing.control.settings import PidGains
from drake_landing.loop import analysis as la
from drake_landing.scenario.loading import load_scenario, resolve_scenario_file


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", help="scenario YAML file or shipped name")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--axis", required=True, choices=la.AXES)
    parser.add_argument("--level", type=int, required=True)
    parser.add_argument("--kp", type=float, nargs="+", default=list(np.arange(10, 41, 2.5)))
    parser.add_argument("--kd", type=float, nargs="+", default=list(np.arange(10, 51, 2.5)))
    parser.add_argument("--ki", type=float, nargs="+", default=[0.0, 2.0, 4.0, 6.0, 8.0])
    parser.add_argument("--min-gm-db", type=float, default=6.0)
    parser.add_argument("--min-pm-deg", type=float, default=45.0)
    parser.add_argument("--top", type=int, default=15)
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(resolve_scenario_file(args.scenario), args.overrides)
    except ConfigError as e:
        parser.exit(2, f"error: {e}\n")
    plants = {v: la.linearize_uav(scenario, v) for v in la.OPERATING_SPEEDS_MPS}
    field = {"pitch": "pitch_levels", "roll": "roll_levels", "yaw": "yaw_levels"}.get(args.axis)
    rows = []
    for kp, kd, ki in itertools.product(args.kp, args.kd, args.ki):
        g = PidGains(kp=float(kp), ki=float(ki), kd=float(kd))
        if field is None:
            controller = dataclasses.replace(scenario.controller, throttle=g)
        else:
            levels = list(getattr(scenario.controller, field))
            levels[args.level - 1] = g
            controller = dataclasses.replace(scenario.controller, **{field: levels})
        s = dataclasses.replace(scenario, controller=controller)
        worst = None
        ok = True
        for v, plant in plants.items():
            m = la.loop_margins(la.loop_model(s, args.axis, args.level, v, plant), points=3000)
            gm, pm = m["gain_margin_db"], m["phase_margin_deg"]
            if (gm is not None and gm < args.min_gm_db) or pm is None or pm < args.min_pm_deg \
                    or m["max_pole_magnitude"] >= 1:
                ok = False
                break
            w = m["gain_crossover_rad_s"]
            worst = (min(worst[0], w), min(worst[1], gm if gm is not None else np.inf),
                     min(worst[2], pm)) if worst else (w, gm if gm is not None else np.inf, pm)
        if ok:
            rows.append((worst[0], kp, ki, kd, worst[1], worst[2]))
    rows.sort(reverse=True)
    print("w_gc_min  kp    ki    kd    gm_min_db pm_min_deg")
    for w, kp, ki, kd, gm, pm in rows[:args.top]:
        print(f"{w:7.3f} {kp:5.1f} {ki:5.1f} {kd:5.1f} {gm:8.2f} {pm:8.1f}")
    return 0 if rows else 1


if __name__ == "__main__":
    raise SystemExit(main())
