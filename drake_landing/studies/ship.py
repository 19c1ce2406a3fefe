"""The ship-landing study's parts (no sweeps here: ``analysis/ship_landing.py`` runs them):
the cell grid, a cell's summary from its runs, the markdown table, and why a deck-fixed cue
is worse: the level-camera estimate of a board that rolls and pitches with the deck."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np

from drake_landing.camera import renderer as camera_lib
from drake_landing.camera.keypoint_camera import X_GC, project_keypoints
from drake_landing.control.deck_window import vertical_loop_accel_mps2
from drake_landing.control.flight_modes import forward_setpoint_m, vertical_setpoint_m
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose.estimator import EstimatorSetup, measure_frame_points
from drake_landing.cues import model as cue_model
from drake_landing.cues.registry import make_cue
from drake_landing.scenario.schema import Scenario
from drake_landing.world.platform_path import PITCH, PLATFORM_STATE_SIZE, ROLL, PlatformState
from drake_landing.world.platform_trajectory import X_WQ_from_state
from drake_landing.world.sea_state import DeckMotion, ShipParams

SEA_STATES = (3, 4, 5, 6)
SPEEDS_MPS = (2.5, 5.0, 7.5)


def cell_overrides(sea_state: int, speed_mps: float, stabilized: bool) -> list[str]:
    """The scenario overrides of one cell (on the shipped ship scenario). A cue fixed to the
    deck rolls and pitches with it, so it is read with the 6-DoF solve: the level camera's
    4-DoF solve refuses a board rolled past about a degree (deck_attitude_sensitivity)."""
    return [f"platform.sea_state: {sea_state}", f"platform.speed_mps: {speed_mps}",
            f"cue.stabilized: {'true' if stabilized else 'false'}", "camera.kind: keypoints",
            *(() if stabilized else ("estimator.level_camera: false",))]


def _percentile(values, q):
    values = [v for v in values if v is not None]
    return float(np.percentile(values, q)) if values else None


def cell_summary(rows: list[dict]) -> dict:
    """A cell's numbers from its runs.csv rows (``monte_carlo.read_runs``): runs, landed
    (within the threshold), safe (the scenario's judge: by default landed, closing speed
    within the limit and at rest on the deck after the touchdown's physics), safe under the
    geometric judge (landed, closing speed and deck attitude within limits), touched down,
    landing error and touchdown closing speed percentiles, the largest deck roll and pitch
    at touchdown, and the share of frames with a valid estimate."""
    touched = [r for r in rows if r["touchdown_surface"] is not None]
    landed = [r for r in rows if r["landed"]]
    safe = [r for r in rows if r.get("safe_touchdown")]
    closing = [-r["touchdown_relative_vz_mps"] for r in touched
               if r["touchdown_relative_vz_mps"] is not None]
    frames = sum((r["sim_time_s"] or 0.0) / 0.1 for r in rows)
    # From the first sight of the cue (the start of tracking) to touchdown, where it came.
    waits = [r["touchdown_time_s"] - r["tracking_start_s"] for r in touched
             if r.get("touchdown_time_s") is not None and r.get("tracking_start_s") is not None]
    valid = sum(r["valid_estimates"] or 0 for r in rows)
    return {
        "runs": len(rows), "landed": len(landed), "safe": len(safe), "touched_down": len(touched),
        "safe_geometric": sum(bool(r.get("safe_touchdown_geometric")) for r in rows),
        "safe_rate": len(safe) / len(rows) if rows else None,
        "landing_error_p50_m": _percentile([r["landing_error_m"] for r in touched], 50),
        "landing_error_p95_m": _percentile([r["landing_error_m"] for r in touched], 95),
        "closing_speed_p50_mps": _percentile(closing, 50),
        "closing_speed_max_mps": max(closing) if closing else None,
        "deck_roll_max_deg": max((abs(r["touchdown_deck_roll_deg"]) for r in touched
                                  if r["touchdown_deck_roll_deg"] is not None), default=None),
        "deck_pitch_max_deg": max((abs(r["touchdown_deck_pitch_deg"]) for r in touched
                                   if r["touchdown_deck_pitch_deg"] is not None), default=None),
        "valid_frame_share": valid / frames if frames else None,
        "sight_to_touchdown_p50_s": _percentile(waits, 50),
        "sight_to_touchdown_p95_s": _percentile(waits, 95),
        "failed_runs": sum(bool(r["error"]) for r in rows),
    }


def _cm(v):
    return "-" if v is None else f"{100 * v:.1f}"


def _num(v, fmt="{:.2f}"):
    return "-" if v is None else fmt.format(v)


def markdown(cells: list[dict]) -> str:
    """The study's table: per sea state and speed, each cue mounting's safe landings, landing
    error and touchdown closing speed."""
    lines = ["Per cell: safe / runs (the physics judge: landed within the threshold, closing "
             "speed within the limit, at rest on the deck after the touchdown's contact "
             "physics), safe under the geometric judge (closing speed and deck attitude "
             "within the limits at first contact); landing error p50 / p95 (cm, every "
             "touchdown); touchdown closing speed p50 / max (m/s); share of frames with a "
             "valid estimate; from the first sight of the cue to touchdown p50 / p95 (s, the "
             "runs that touch down).",
             "", "| sea state | speed | cue | safe | safe (geometric) | landed | error p50 / "
             "p95 (cm) | closing p50 / max (m/s) | max deck roll / pitch (deg) | "
             "valid frames | sight to touchdown p50 / p95 (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in cells:
        s = c["summary"]
        lines.append(
            f"| {c['sea_state']} | {c['speed_mps']:g} m/s | "
            f"{'stabilised' if c['stabilized'] else 'deck-fixed'} | {s['safe']} / {s['runs']} "
            f"({_num(100 * s['safe_rate'] if s['safe_rate'] is not None else None, '{:.0f}')} %)"
            f" | {s.get('safe_geometric', '-')} | {s['landed']} |"
            f" {_cm(s['landing_error_p50_m'])} / "
            f"{_cm(s['landing_error_p95_m'])} | {_num(s['closing_speed_p50_mps'])} / "
            f"{_num(s['closing_speed_max_mps'])} | {_num(s['deck_roll_max_deg'], '{:.1f}')} / "
            f"{_num(s['deck_pitch_max_deg'], '{:.1f}')} | "
            f"{_num(100 * s['valid_frame_share'] if s['valid_frame_share'] is not None else None, '{:.0f}')} % | "  # noqa: E501
            f"{_num(s.get('sight_to_touchdown_p50_s'), '{:.1f}')} / "
            f"{_num(s.get('sight_to_touchdown_p95_s'), '{:.1f}')} |")
    return "\n".join(lines) + "\n"


def sea_state_table(scenario: Scenario, sea_states=SEA_STATES, speeds=SPEEDS_MPS,
                    seed: int = 0) -> list[dict]:
    """The deck motion each cell flies in (the model's significant single amplitudes, 2
    sigma): wave height and period at the model scale, hull heave, roll, pitch, the pad's
    heave and vertical speed."""
    out = []
    for ss in sea_states:
        for speed in speeds:
            p = copy.deepcopy(scenario.platform)
            p.sea_state, p.speed_mps = ss, speed
            motion = DeckMotion(ShipParams.from_platform(p), seed)
            out.append({"sea_state": ss, "speed_mps": speed, "hs_m": motion.hs_m,
                        "tp_s": motion.tp_s, **motion.significant_amplitudes()})
    return out


def hover_uav_state(scenario: Scenario, platform_state: np.ndarray) -> np.ndarray:
    """The UAV at its hover point: level, on the ship's heading, the camera at the forward
    and vertical setpoints from the cue's mean (level) place."""
    cue_level = copy.deepcopy(scenario.cue)
    cue_level.stabilized = True
    X_WQ = X_WQ_from_state(platform_state, cue_level)
    fwd, vert = forward_setpoint_m(scenario), vertical_setpoint_m(scenario)
    yaw = PlatformState(platform_state).yaw
    c, s = math.cos(yaw), math.sin(yaw)
    p_cue = X_WQ.translation()
    cam = p_cue - np.array([c * fwd, s * fwd, -vert])
    x = np.zeros(12)
    x[0] = cam[0] - scenario.camera.offset_forward_m * c
    x[1] = cam[1] - scenario.camera.offset_forward_m * s
    x[2] = cam[2] - scenario.camera.offset_up_m
    x[5] = yaw
    return x


def deck_attitude_sensitivity(scenario: Scenario, attitudes_deg, noise_px: float = 0.3,
                              frames: int = 20, seed: int = 0) -> list[dict]:
    """Why the deck-fixed cue is worse, frame by frame: the UAV at its hover point, the deck
    at rest at (roll, pitch) deg, the cue's corners projected (with noise_px of pixel noise,
    `frames` draws) and solved as the estimator does (its level-camera PnP), for the stabilised and
    the deck-fixed board. Errors are against the level truth the controllers need (the
    camera relative to the board's centre in the ship's level heading frame). Returns per
    (mounting, roll, pitch): the share of frames accepted and the mean absolute fwd, side,
    vert (m) and yaw (deg) errors of the accepted ones; and with the acceptance checks off,
    the level fit's RMS reprojection error (px) and its mean absolute errors (``fit_*``):
    how far a rolled or pitched board is from what the 4-DoF model can explain."""
    from drake_landing.camera.gimbal_frame import X_WG_from_state
    K = camera_lib.opencv_camera_matrix(scenario.camera)
    setup = EstimatorSetup.from_scenario(scenario, K)
    rng = np.random.default_rng(seed)
    unchecked = dataclasses.replace(setup.estimator, max_reprojection_error_px=1e9,
                                    max_abs_yaw_deg=180.0)
    out = []
    for stabilized in (True, False):
        cue = copy.deepcopy(scenario.cue)
        cue.stabilized = stabilized
        corners_Q = make_cue(cue).points_Q
        for roll_deg, pitch_deg in attitudes_deg:
            state = np.zeros(PLATFORM_STATE_SIZE)
            state[2] = scenario.platform.deck_height_m
            state[ROLL], state[PITCH] = math.radians(roll_deg), math.radians(pitch_deg)
            x = hover_uav_state(scenario, state)
            X_WC = X_WG_from_state(x, scenario.camera) @ X_GC
            level = copy.deepcopy(cue)
            level.stabilized = True
            truth = cue_model.relative_pose(X_WC, X_WQ_from_state(state, level))
            X_WQ = X_WQ_from_state(state, cue)
            errors, fit_errors, fit_rms, accepted = [], [], [], 0
            for _ in range(frames):
                uv = project_keypoints(K, X_WC, X_WQ, corners_Q, scenario.camera.width,
                                       scenario.camera.height, 1e3, noise_px, rng)
                fit = pnp.estimate_pose(K, setup.corners_Q, uv, unchecked)
                if fit is not None:
                    fit_rms.append(fit.reprojection_error_px)
                    fit_errors.append(np.abs(fit.as_array() - truth))
                # As the estimator solves it (the inner corners alone if all do not fit).
                pose = measure_frame_points(setup, None, uv, None)[0]
                if pose is None:
                    continue
                accepted += 1
                errors.append(np.abs(pose.as_array() - truth))
            mean = np.mean(errors, axis=0) if errors else np.full(4, np.nan)
            fit_mean = np.mean(fit_errors, axis=0) if fit_errors else np.full(4, np.nan)
            out.append({"stabilized": stabilized, "roll_deg": roll_deg, "pitch_deg": pitch_deg,
                        "accepted_share": accepted / frames,
                        "fwd_error_m": float(mean[0]), "side_error_m": float(mean[1]),
                        "vert_error_m": float(mean[2]),
                        "yaw_error_deg": float(math.degrees(mean[3])),
                        "fit_rms_px": float(np.mean(fit_rms)) if fit_rms else math.nan,
                        "fit_side_error_m": float(fit_mean[1]),
                        "fit_vert_error_m": float(fit_mean[2]),
                        "fit_yaw_error_deg": float(math.degrees(fit_mean[3]))})
    return out


# The lull the ship's scenario waited for before it rode the heave, and the share it rides.
LULL_HEAVE_M, LULL_RATE_MPS, RIDE_FRACTION = 0.15, 0.4, 0.8


def lull_benefit(scenario: Scenario, seeds: int = 40, duration_s: float = 120.0,
                 dt: float = 0.01) -> dict:
    """Why land in a lull or riding the heave, on the sea model alone: a descent (the
    autopilot's first-order vertical loop at the landing throttle, from the hover height
    above the pad's mean) started at every 0.1 s of `seeds` seeded records, judged by the
    safe-touchdown limits: all starts; those in a lull of the cue's heave (the mode
    selector's test on the exact heave about its heave_filter_s mean and its exact rate,
    what the deck model estimates; the scenario's lull, or LULL_*); and all starts riding
    a fraction of the cue's heave (the scenario's heave_follow_fraction, or RIDE_FRACTION;
    followed exactly). Returns the unsafe shares and what made them."""
    k = scenario.controller
    quiet_m, quiet_mps = (k.landing_quiet_heave_m, k.landing_quiet_rate_mps) \
        if k.landing_quiet_heave_m > 0 else (LULL_HEAVE_M, LULL_RATE_MPS)
    ride = k.heave_follow_fraction or RIDE_FRACTION
    counts = {name: [0, 0, 0, 0, 0] for name in ("all", "lull", "ride")}  # n, unsafe, vz, ..
    t = np.arange(0.0, duration_s, dt)
    a_mean = 1.0 - math.exp(-dt / max(k.heave_filter_s, dt))
    for seed in range(seeds):
        deck = deck_signals(scenario, seed, t)
        cue_z = deck["cue_heave_m"]
        mean = np.zeros_like(cue_z)
        for i in range(1, len(t)):
            mean[i] = mean[i - 1] + a_mean * (cue_z[i] - mean[i - 1])
        heave = cue_z - mean
        rate = np.gradient(cue_z, t)
        for i0 in range(int(20.0 / dt), len(t) - int(5.0 / dt), int(0.1 / dt)):
            quiet = abs(heave[i0]) <= quiet_m and abs(rate[i0]) <= quiet_mps
            held = _descent_fails(scenario, deck, heave, rate, t, i0, 0.0)  # all and lull's
            ridden = _descent_fails(scenario, deck, heave, rate, t, i0, ride)
            for name, fails, on in (("all", held, True), ("lull", held, quiet),
                                    ("ride", ridden, True)):
                if on:
                    c = counts[name]
                    c[0] += 1
                    c[1] += any(fails)
                    for j, f in enumerate(fails):
                        c[2 + j] += f
    return {name: {"starts": c[0], "unsafe_share": c[1] / c[0] if c[0] else None,
                   "closing_share": c[2] / c[0] if c[0] else None,
                   "pitch_share": c[3] / c[0] if c[0] else None,
                   "roll_share": c[4] / c[0] if c[0] else None}
            for name, c in counts.items()}


def _descent_fails(scenario: Scenario, deck: dict, heave, rate, t, i0: int,
                   fraction: float) -> tuple[bool, bool, bool]:
    """(closing too fast, pitch, roll past the limits) at the touchdown of a descent started
    at t[i0], riding fraction of the cue's heave (its rate added to the descent's)."""
    k, lim = scenario.controller, scenario.landing
    v_cmd = k.landing_throttle_pct * 0.01 * scenario.autopilot.max_vertical_speed_mps
    gain = scenario.autopilot.vertical_speed_gain_per_s
    dt = t[1] - t[0]
    pad_z = deck["pad_heave_m"]
    z, vz, i = k.hover_height_m - scenario.uav.body_size_m[2] / 2 + fraction * heave[i0], \
        fraction * rate[i0], i0
    while z > pad_z[i] and i < len(t) - 1:
        vz += vertical_loop_accel_mps2(gain, v_cmd + fraction * rate[i], vz) * dt
        z += vz * dt
        i += 1
    pad_vz = (pad_z[min(i + 1, len(t) - 1)] - pad_z[max(i - 1, 0)]) / (2 * dt)
    return (pad_vz - vz > lim.max_touchdown_vz_mps,
            abs(math.degrees(deck["pitch_rad"][i])) > lim.max_deck_pitch_deg,
            abs(math.degrees(deck["roll_rad"][i])) > lim.max_deck_roll_deg)


# What the deck predictor is given, each with the noise of its measurement: the cue's heave
# (a stabilised cue shows only that, the relative-state filter's deck model estimates it),
# and the pad's heave, roll and pitch (seen with a deck-fixed cue or the deck in view).
PREDICTED_SIGNALS = {"cue_heave_m": 0.02, "pad_heave_m": 0.02,
                     "roll_rad": math.radians(0.3), "pitch_rad": math.radians(0.3)}


def deck_signals(scenario: Scenario, seed: int, times: np.ndarray) -> dict:
    """The sea model's truth of each PREDICTED_SIGNALS signal at the times (a seeded sea)."""
    p = scenario.platform
    heave, pitch, roll = DeckMotion(ShipParams.from_platform(p), seed).hull_history(times)
    cue_aft = p.pad_aft_m - scenario.cue.forward_offset_m
    return {"cue_heave_m": heave + cue_aft * np.sin(pitch),
            "pad_heave_m": heave + p.pad_aft_m * np.sin(pitch),
            "roll_rad": roll, "pitch_rad": pitch}


def prediction_error(scenario: Scenario, horizons_s, seeds: int = 10,
                     duration_s: float = 180.0, start_s: float = 30.0) -> dict:
    """The deck predictor (``estimation.deck_prediction.ArPredictor``, its defaults) on the
    sea model: each signal sampled at its step with its measurement noise, forecast from
    every sample after start_s at each horizon; per signal and horizon the forecast's rms
    error against the truth over the signal's own spread (0: perfect, 1: no better than its
    mean), persistence's (the last measurement held) beside it, and the share of the truth
    within the forecast's 2-sigma band (its confidence; 0.95 when calibrated)."""
    from drake_landing.estimation.deck_prediction import ArPredictor
    step_s = ArPredictor().step_s
    steps = [max(1, int(round(h / step_s))) for h in horizons_s]
    times = np.arange(0.0, duration_s, step_s)
    rng = np.random.default_rng([scenario.seed, 0xDEC])
    out = {}
    for name, noise in PREDICTED_SIGNALS.items():
        errors = {h: [] for h in steps}
        held = {h: [] for h in steps}
        inside = {h: [] for h in steps}
        spread = []
        for seed in range(seeds):
            truth = deck_signals(scenario, seed, times)[name]
            measured = truth + rng.normal(0.0, noise, len(truth))
            predictor = ArPredictor()
            for i in range(len(times) - max(steps)):
                predictor.update(measured[i])
                if times[i] < start_s:
                    continue
                mean, std = predictor.forecast(max(steps))
                for h in steps:
                    e = mean[h - 1] - truth[i + h]
                    errors[h].append(e)
                    held[h].append(measured[i] - truth[i + h])
                    inside[h].append(abs(e) <= 2 * std[h - 1])
            spread.append(np.var(truth[times >= start_s]))
        sigma = math.sqrt(float(np.mean(spread)))
        out[name] = {"sigma": sigma, "horizons": [
            {"horizon_s": h * step_s,
             "error_rel": float(np.sqrt(np.mean(np.square(errors[h])))) / sigma,
             "persistence_rel": float(np.sqrt(np.mean(np.square(held[h])))) / sigma,
             "within_2_sigma": float(np.mean(inside[h]))} for h in steps]}
    return out


def landing_timeline(scenario: Scenario, output_dir, seeds=range(20),
                     warmup_s: float = 20.0, horizon_s: float = 3.0) -> dict:
    """One landing's timeline, for the figure: the first of ``seeds`` whose landing is
    decided at least warmup_s after the first sight of the cue (the deck predictor's
    warm-up), flown and logged under output_dir/seed_<n>/. The deck's heave at the pad
    (truth) and the UAV's height, the filter's estimate of the cue's heave, the deck
    predictor's forecast of it at the decision (``ArPredictor`` on that estimate every 0.2
    s, mean and 2-sigma band), the decision, the touchdown and the foot loads after it."""
    import csv
    from pathlib import Path

    from drake_landing.estimation.deck_prediction import ArPredictor
    from drake_landing.sim.run import RunOptions, run
    for seed in seeds:
        s = copy.deepcopy(scenario)
        s.seed = seed
        out = Path(output_dir) / f"seed_{seed}"
        result = run(s, RunOptions(output_dir=out, figures=False, quiet=True))
        rows = list(csv.DictReader((out / "log.csv").read_text().splitlines()))
        t = np.array([float(r["t"]) for r in rows])
        landing = [i for i, r in enumerate(rows) if r["mode"] == "landing"]
        if not landing or result.get("tracking_start_s") is None or \
                t[landing[0]] - result["tracking_start_s"] < warmup_s:
            continue
        i_decide = landing[0]
        predictor, step = ArPredictor(warmup_s=warmup_s), 2  # 0.2 s of the 0.1 s log
        heave = np.array([float(r["kf_wave_z"] or "nan") for r in rows])
        for i in range(0, i_decide + 1, step):
            if np.isfinite(heave[i]):
                predictor.update(heave[i])
        n = int(round(horizon_s / predictor.step_s))
        mean, std = predictor.forecast(n)
        loads = list(csv.DictReader((out / "touchdown.csv").read_text().splitlines()))
        column = {k: np.array([float(r[k]) for r in rows]) for k in ("platform_z", "uav_z")}
        return {"seed": seed, "result": result, "t": t, "pad_z_m": column["platform_z"],
                "uav_z_m": column["uav_z"], "cue_heave_estimate_m": heave,
                "decision_s": float(t[i_decide]),
                "forecast_t": t[i_decide] + predictor.step_s * np.arange(1, n + 1),
                "forecast_m": mean, "forecast_std_m": std,
                "predictor_ready": predictor.ready,
                "touchdown_s": result["touchdown_time_s"],
                "load_t": result["touchdown_time_s"] + np.array([float(r["t_s"])
                                                                  for r in loads]),
                "foot_loads_n": np.array([[float(r[k]) for k in r if k.startswith(
                    "foot_load")] for r in loads])}
    raise ValueError(f"no landing decided {warmup_s} s after the first sight in the seeds")
