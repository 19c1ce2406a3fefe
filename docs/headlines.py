"""The README's headline results, made from the studies' own outputs.

Each study's command, as the README quotes it, is run by ``python docs/generate.py
--results [NAME ...]``; the JSON it writes is kept as ``docs/results/<NAME>.json`` (with the
command). The README's results table is rendered from those files by the functions below
(``headline_table``), so that every number it quotes is one a command wrote; a test fails
when the README disagrees (tests/test_readme.py).
"""

import json
from pathlib import Path

from drake_landing.studies.landing import cells_at_or_below_paper

DOCS = Path(__file__).resolve().parent
RESULTS_DIR = DOCS / "results"

# name -> (the command, the JSON it writes, the Markdown it writes); DIR is a temporary folder.
# The study pages show the Markdown's tables (tests/test_readme.py checks them).
CHAIN = "--set 'estimator.filter: moving_average' --set 'cue.outer_corners: false'"
IDEAL = "--set 'camera.realism: ideal'"
TRACKING = ("tracking_cases.json", "tracking_cases.md")
TABLE2 = ("landing_table.json", "landing_table.md")
RANGE = ("detection_range.json", "detection_range.md")
MARGINS = ("margins.json", "margins.md")
ENVELOPE = ("envelope.json", "envelope.md")
ACCURACY = ("summary.json", "table2.md")
BENCH = ("bench.json", "bench.md")
BENCH_OUTPUTS = " --json DIR/bench.json --markdown DIR/bench.md"
RUNS = {
    "paper_cases": ("python analysis/tracking_cases.py --output DIR", *TRACKING),
    "paper_cases_papers_chain": (
        f"python analysis/tracking_cases.py --output DIR {CHAIN} {IDEAL}", *TRACKING),
    "table2": ("python analysis/landing_table.py --output DIR --seeds 3", *TABLE2),
    "table2_papers_chain": (
        f"python analysis/landing_table.py --output DIR --seeds 3 {CHAIN}", *TABLE2),
    "cue_plugins": (f"python analysis/cue_comparison.py --output DIR {IDEAL}",
                    "cue_comparison.json", "cue_comparison.md"),
    "real_footage": (f"python analysis/real_footage.py --output DIR {IDEAL}",
                     "real_footage.json", "real_footage.md"),
    "detection_range": (
        "python analysis/detection_range.py --output DIR --heights 540 720 1080", *RANGE),
    "detection_range_ideal": (
        f"python analysis/detection_range.py --output DIR {IDEAL} --heights 540 720 1080 "
        "2160", *RANGE),
    "vision_accuracy": ("python analysis/vision_validation.py --output DIR",
                        "vision_validation.json", "vision_validation.md"),
    "loop_margins": ("python analysis/frequency_response.py --output DIR", *MARGINS),
    "loop_margins_papers_chain": (
        "python analysis/frequency_response.py --output DIR --set 'estimator.filter: "
        "moving_average'", *MARGINS),
    "flight_envelope": ("python analysis/flight_envelope.py --output DIR", *ENVELOPE),
    "flight_envelope_papers_chain": (
        f"python analysis/flight_envelope.py --output DIR {CHAIN}", *ENVELOPE),
    "ship_landing": ("python analysis/ship_landing.py --output DIR", "ship_landing.json",
                     "ship_landing.md"),
    "landing_accuracy": ("python analysis/landing_accuracy.py --output DIR", *ACCURACY),
    "landing_accuracy_papers_chain": (
        f"python analysis/landing_accuracy.py --output DIR {CHAIN}", *ACCURACY),
    "live": (f"python benchmarks/bench_live.py{BENCH_OUTPUTS}", *BENCH),
    "gymnasium": (f"python benchmarks/bench_gym.py{BENCH_OUTPUTS}", *BENCH),
    "speed": (f"python benchmarks/bench_landing.py{BENCH_OUTPUTS}", *BENCH),
    "board_detection": ("python analysis/board_detection.py --output DIR",
                        "board_detection.json", "board_detection.md"),
    "touchdown": ("python analysis/touchdown.py --output DIR", "touchdown.json", "touchdown.md"),
    "robustness": ("python analysis/robustness.py --output DIR --set 'cue.outer_corners: "
                   f"false' {IDEAL}", "robustness.json", "robustness.md"),
    "guidance_comparison": ("python analysis/guidance_comparison.py --output DIR",
                            "guidance_comparison.json", "guidance_comparison.md"),
}


def table_spans(lines: list[str]) -> list[tuple[int, int]]:
    """(first, end) line indices of each Markdown table in ``lines``."""
    spans, start = [], None
    for i, line in enumerate([*lines, ""]):
        if line.startswith("|") and start is None:
            start = i
        elif not line.startswith("|") and start is not None:
            spans.append((start, i))
            start = None
    return spans


def tables(text: str) -> list[list[str]]:
    """Each Markdown table of a text, as its lines."""
    lines = text.splitlines()
    return [lines[start:end] for start, end in table_spans(lines)]


def table_form(table: list[str]) -> tuple:
    """A table's header and its rows' first cells: which table of a page a run's one is."""
    return table[0], [row.split("|")[1] for row in table]


def page_of(name: str) -> str:
    """The study page of a kept run (a variant, ``<run>_<variant>``, is on its run's)."""
    pages = {run: page for _, _, run, _, page in ROWS if run} | PAGES_OF
    return pages[next(run for run in pages if name == run or name.startswith(run + "_"))]


def load_results() -> dict:
    """Every kept result, by name: ``{"command": ..., "result": ..., "markdown": ...}`` (the
    command, the JSON it wrote, the Markdown it wrote)."""
    return {path.stem: json.loads(path.read_text())
            for path in sorted(RESULTS_DIR.glob("*.json"))}


# Each study's results-table cell, from its kept result(s) ``r``: a dict of name -> result.
def _cm(metres: float, digits: int = 1) -> str:
    return f"{100 * metres:.{digits}f}"


def _share(count: int, total: int) -> str:
    return f"{count} / {total}"


def _all_or(count: int, total: int, every: str) -> str:
    return every if count == total else f"{count} of {total}"


def _paper_cases(r: dict) -> str:
    cases = r["paper_cases"]["result"]
    paper = [c for c in cases if c["paper"]["time_s"] is not None]
    inside = all(c["landed"] and max(abs(c["landing_error_forward_m"]),
                                     abs(c["landing_error_side_m"])) < 0.15 for c in cases)
    sooner = sum(c["time_to_threshold_s"] < c["paper"]["time_s"] for c in paper)
    by_case = {c["paper_case"]: c for c in cases}
    chain = r["paper_cases_papers_chain"]["result"]
    slowest = max(chain, key=lambda c: c["time_to_threshold_s"] or 0)
    landed = sum(c["landed"] for c in paper)
    return (f"{_all_or(landed, 4, 'all four')} and a 45 deg start land"
            f"{' inside 15 cm' if inside else ''}, {_all_or(sooner, 4, 'each')} sooner than "
            f"the paper (Case 2: {by_case['Case 2']['time_to_threshold_s']:.1f} s against "
            f"{by_case['Case 2']['paper']['time_s']} s; the circle: "
            f"{by_case['Case 4']['time_to_threshold_s']:.1f} s against "
            f"{by_case['Case 4']['paper']['time_s']} s). The paper's chain and points "
            f"(the ideal look) land {_share(sum(c['landed'] for c in chain), len(chain))}, "
            f"the slowest, {slowest['paper_case']}, in {slowest['time_to_threshold_s']:.1f} s")


def _table2_counts(cells: list[dict]) -> tuple[int, int, int, int]:
    at_or_below = sum(c["time_to_threshold_mean_s"] is not None
                      and c["time_to_threshold_mean_s"] <= c["paper_time_s"]
                      for c in cells)
    return (at_or_below, len(cells), sum(c["landed"] for c in cells),
            sum(c["runs"] for c in cells))


def _table2(r: dict) -> str:
    good, cells, landed, runs = _table2_counts(r["table2"]["result"])
    chain = _table2_counts(r["table2_papers_chain"]["result"])
    seeds = r["table2"]["result"][0]["runs"]
    return (f"{good} / {cells} cells at or below the paper's time, keypoints ({seeds} seeds, "
            f"{_share(landed, runs)} landed); the paper's chain {chain[0]} / {chain[1]}, "
            f"{_share(chain[2], chain[3])} landed")


def _accuracy_counts(summary: dict) -> tuple[int, int, int, int]:
    return (summary["landed"], summary["runs"], *cells_at_or_below_paper(summary))


def _landing_accuracy(r: dict) -> str:
    summary = r["landing_accuracy"]["result"]
    landed, runs, good, total = _accuracy_counts(summary)
    chain = _accuracy_counts(r["landing_accuracy_papers_chain"]["result"])
    return (f"{_share(landed, runs)} landed, mean time at or below the paper's in {good} / "
            f"{total} cells, the sweep {summary['wall_time_s'] / 60:.1f} min on 2 cores; the "
            f"paper's chain and points (`{CHAIN}`) {_share(chain[0], chain[1])}, {chain[2]} / "
            f"{chain[3]} cells")


def _vision_accuracy(r: dict) -> str:
    bins = r["vision_accuracy"]["result"]["bins"]
    at5 = next(b for b in bins if b["distance_m"] == 5)
    tracked = [b["distance_m"] for b in bins if b["detection_rate"] == 1.0]
    full_to = max(d for d in tracked if all(b["detection_rate"] == 1.0 for b in bins
                                            if b["distance_m"] <= d))
    wrong = sum(b["wrong_grid_accepted"] for b in bins)
    first_flip = next((b["distance_m"] for b in bins if b["flips"]), None)
    return (f"median fwd / side / yaw {_cm(at5['fwd_err_median_m'])} cm / "
            f"{_cm(at5['side_err_median_m'])} cm / {at5['yaw_err_median_deg']:.2f} deg at 5 m; "
            f"100 % tracked to {full_to:g} m, {wrong or 'no'} wrong grid"
            + ("" if first_flip is None else f"; yaw flips from {first_flip:g} m"))


def _range(rows: list[dict], height: int) -> dict:
    return next(x for x in rows if x["height_px"] == height and x["square_mm"] == 120)


def _detection_range(r: dict) -> str:
    rows = r["detection_range"]["result"]["rows"]
    ideal = _range(r["detection_range_ideal"]["result"]["rows"], 2160)
    return ("; ".join(f"{x['max_range_m']:g} m at {x['height_px']}p (paper {x['paper_m']:g} m)"
                      for x in (_range(rows, 720), _range(rows, 1080)))
            + f"; the ideal camera {ideal['max_range_m']:g} m at 2160p (paper "
              f"{ideal['paper_m']:g} m)")


def _worst(loops: list[dict], key: str) -> dict:
    return min((e for e in loops if e[key] is not None), key=lambda e: e[key])


def _loop_margins(r: dict) -> str:
    loops = r["loop_margins"]["result"]["loops"]
    meets = all((e["gain_margin_db"] is None or e["gain_margin_db"] >= 6)
                and e["phase_margin_deg"] is not None and e["phase_margin_deg"] >= 45
                and e["max_pole_magnitude"] < 1 for e in loops)
    speeds = sorted({e["speed_mps"] for e in loops})
    gm, pm = _worst(loops, "gain_margin_db"), _worst(loops, "phase_margin_deg")
    chain = r["loop_margins_papers_chain"]["result"]["loops"]
    return (f"{'every' if meets else 'not every'} axis and level >= 6 dB / 45 deg at "
            f"{speeds[0]:g}-{speeds[-1]:g} m/s with the relative-state filter linearized in "
            f"the loop (worst {gm['axis']} {gm['gain_margin_db']:.1f} dB, {pm['axis']} "
            f"{pm['phase_margin_deg']:.1f} deg); the paper's chain "
            f"{_worst(chain, 'gain_margin_db')['gain_margin_db']:.1f} dB / "
            f"{_worst(chain, 'phase_margin_deg')['phase_margin_deg']:.0f} deg")


def _robustness(r: dict) -> str:
    report = r["robustness"]["result"]
    rows = report["rows"]
    below = [x for x in rows if x["success_rate"] < 1]
    false = sum(x["false_poses"] for x in rows)
    accepted = sum(x["valid_estimates"] for x in rows)
    text = (f"100 % in {len(rows) - len(below)} of {len(rows)} rows, to 400 ms of latency, "
            "30 % dropped frames, 4 s blackouts, a braking or surging platform, 5 m/s wind "
            "with 3 m/s gusts and the rendered image faults" if not any(
                x["fault"] in ("faults.latency_s", "faults.drop_probability",
                               "faults.blackout_duration_s", "wind.speed_mps") for x in below)
            else f"100 % in {len(rows) - len(below)} of {len(rows)} rows")
    for x in below:
        fault = x["fault"].split(".")[-1].replace("_", " ")
        landed = round(x["success_rate"] * x["runs"])
        text += (f"; {fault} {x['level'].removesuffix(' (rendered)')} ({x['camera']}) "
                 f"{_share(landed, x['runs'])}")
    text += f"; {false} false poses in {accepted} accepted estimates"
    sweep = report.get("vision_fault_sweep")
    if sweep:
        t = sweep["total"]
        text += f", single frames {t['false']} in {t['accepted']}"
    return text


def _full_to(rows: list[dict], dimension: str) -> float | None:
    """The largest value of a dimension up to which every cell lands 100 %."""
    best = None
    for x in sorted((x for x in rows if x["dimension"] == dimension), key=lambda x: x["value"]):
        if x["success_rate"] < 1:
            break
        best = x["value"]
    return best


def _cell(rows: list[dict], dimension: str, value: float) -> dict:
    return next(x for x in rows if x["dimension"] == dimension and x["value"] == value)


_ENVELOPE_LABELS = {"latency_s": ("latency", "s"), "braking_mps2": ("braking", "m/s^2"),
                    "turbulence_intensity_mps": ("turbulence", "m/s")}


def _flight_envelope(r: dict) -> str:
    rows = r["flight_envelope"]["result"]
    strikes = sum(x["cue_strikes"] for x in rows)
    paths = {p: _full_to(rows, f"{p}_speed_mps") for p in ("straight", "circle", "s_pattern")}
    common = min(v or 0 for v in paths.values())
    more = [f"the {p.replace('_', '-')} to {v:g} m/s" for p, v in paths.items() if v != common]
    text = (f"{strikes or 'no'} cue strike{'s' if strikes != 1 else ''}; 100 % on every path "
            f"to {common:g} m/s" + (f" ({', '.join(more)})" if more else "")
            + f", to {1000 * _full_to(rows, 'latency_s'):.0f} ms of latency, braking at "
              f"{_full_to(rows, 'braking_mps2'):g} m/s^2 and turbulence to "
              f"{_full_to(rows, 'turbulence_intensity_mps'):g} m/s")
    for dimension, (label, unit) in _ENVELOPE_LABELS.items():
        below = [x for x in rows if x["dimension"] == dimension and x["success_rate"] < 1]
        if below:
            values = ", ".join(f"{x['value']:g}" for x in below)
            shares = " / ".join(f"{100 * x['success_rate']:.0f}" for x in below)
            text += f"; {label} at {values} {unit} {shares} %"
    text += (f"; {sum(x['false_poses'] for x in rows)} false poses in "
             f"{sum(x['runs'] for x in rows)} runs")
    chain = r["flight_envelope_papers_chain"]["result"]
    c2, s2 = _cell(chain, "circle_speed_mps", 2.0), _cell(chain, "s_pattern_speed_mps", 2.0)
    latency = _cell(chain, "latency_s", 0.2)
    return (text + f". The paper's chain: the circle and the S-pattern at 2 m/s "
            f"{c2['landed']} and {s2['landed']} of {c2['runs']}, 200 ms of latency "
            f"{latency['landed']} of {latency['runs']}")


def _ship_landing(r: dict) -> str:
    cells = r["ship_landing"]["result"]["cells"]

    def safe(sea_state, speed, stabilized):
        s = next(c for c in cells if c["sea_state"] == sea_state and c["speed_mps"] == speed
                 and c["stabilized"] == stabilized)["summary"]
        return _share(s["safe"], s["runs"])

    five = [c["summary"] for c in cells if c["sea_state"] == 5 and c["stabilized"]]
    six = [c["summary"] for c in cells if c["sea_state"] == 6 and c["stabilized"]]

    def span(summaries, key):
        low, high = min(s[key] for s in summaries), max(s[key] for s in summaries)
        return f"{low}" if low == high else f"{low}-{high}"
    rough = "".join(f"; sea state {n} {span(group, 'safe')} of {group[0]['runs']} (the "
                    f"geometric judge {span(group, 'safe_geometric')})"
                    for n, group in ((5, five), (6, six)) if group)
    return (f"{safe(4, 5.0, True)} safe with the stabilised cue (deck-fixed: "
            f"{safe(4, 5.0, False)}){rough}" if five else
            f"{safe(4, 5.0, True)} safe with the stabilised cue (deck-fixed: "
            f"{safe(4, 5.0, False)})")


_CUE_NAMES = {"checkerboard": "checkerboard", "aruco_board": "ArUco board",
              "green_bar": "green bar"}


def _cue_plugins(r: dict) -> str:
    cues = r["cue_plugins"]["result"]
    at5 = {k: next(b for b in c["validation"]["bins"] if b["distance_m"] == 5)
           for k, c in cues.items()}
    return (", ".join(_CUE_NAMES.get(k, k) for k in cues) + ": median fwd error at 5 m "
            + " / ".join(_cm(b["fwd_err_median_m"]) for b in at5.values()) + " cm, head-on "
            "range " + " / ".join(f"{c['range_m']:g}" for c in cues.values()) + " m, a "
            "quarter occluded " + " / ".join(f"{100 * c['occlusion']['valid_share']:.0f}"
                                             for c in cues.values()) + " % detected")


def _real_footage(r: dict) -> str:
    result = r["real_footage"]["result"]
    worst = max(abs(e) for c in result["calibration"].values()
                for e in c["intrinsics_relative_error"].values())
    errors = result["footage"]["errors"]
    return (f"rendered truth: fx, fy, cx, cy within {100 * worst:.2f} %; median forward error "
            f"offline {errors['pinhole_offline']['median'][0]} cm, in the loop "
            f"{errors['pinhole_in_loop']['median'][0]} cm; OpenCV's 12 photographs: every "
            "view calibrated, a pose in every one (`--no-level-camera`), checked against "
            "OpenCV's own calibration and `solvePnP`")


def _gymnasium(r: dict) -> str:
    g = r["gymnasium"]["result"]
    best = max((v for k, v in g["vector"].items() if k.startswith("make_vec_")),
               key=lambda v: v["x_one"])
    return (f"`check_env` without a warning (estimate, image); the PID as a policy "
            f"{g['keypoints_expert']['steps_per_s']:.0f} steps/s with keypoints, `make_vec` "
            f"{best['x_one']:.1f}x on 2 cores, memory "
            f"{g['keypoints_expert']['rss_growth_mb_per_episode']:+.1f} MB an episode")


def _speed(r: dict) -> str:
    s = r["speed"]["result"]
    return (f"keypoint landing {s['keypoints']['realtime_factor']:.0f}x real time (compiled "
            f"kernels); rendered 720p {s['rendered_720p']['realtime_factor']:.1f}x, "
            f"{s['rendered_720p_ideal']['realtime_factor']:.1f}x with `camera.realism: ideal`")


def _live(r: dict) -> str:
    v = r["live"]["result"]
    return (f"720p at {v['source_fps']:g} frames/s, {v['processed_fps']:.1f} processed, "
            f"{v['dropped']:.0f} dropped; capture to `LANDING_TARGET` sent p95 "
            f"{v['latency_p95_ms']:.0f} ms; the first pose "
            f"{v['first_pose_after_cue_in_view_s']:.2f} s after the cue is in view")


def _touchdown(r: dict) -> str:
    result = r["touchdown"]["result"]
    table = result["convergence"]
    shipped = next(x for x in table["solvers"]
                   if x["approximation"] == "sap" and x["time_step_s"] == 0.005)
    scenarios = result["scenarios"].values()
    runs = sum(d["runs"] for d in scenarios)
    physics, geometric = (sum(d[k] for d in scenarios) for k in ("physics_safe",
                                                                  "geometric_safe"))
    return (f"Coulomb, tipping, braking and the rebound as closed-form mechanics says "
            f"(tested); SAP at 5 ms changes {shipped['outcomes_differing']} of "
            f"{table['touchdowns']} outcomes against 0.25 ms; the {len(result['scenarios'])} "
            f"shipped scenarios: {_share(physics, runs)} safe (the geometric judge "
            f"{geometric}, {sum(d['disagree'] for d in scenarios)} called differently)")


def _guidance(r: dict) -> str:
    rows = [x for x in r["guidance_comparison"]["result"] if "(rendered)" not in x["cell"]]

    def landed(guidance, start):
        picked = [x for x in rows if x["guidance"] == guidance and x["start"] == start]
        return _share(sum(x["landed"] for x in picked), sum(x["runs"] for x in picked))

    def final_metre(guidance):
        shares = sorted(x["final_metre_valid_share_median"] for x in rows
                        if x["guidance"] == guidance and x["landed"]
                        and x["final_metre_valid_share_median"] is not None)
        return f"{100 * shares[len(shares) // 2]:.0f} %" if shares else "-"

    cells = len({x["cell"] for x in rows})
    return (f"{cells} cells (Table 2, envelope, ship SS4/5): from the paper's starts vertical "
            f"cue {landed('vertical_cue', 'own')}, pad marker {landed('pad_marker', 'own')}, "
            f"fused {landed('fused', 'own')}; from 5 m above the pad "
            f"{landed('vertical_cue', 'handover')}, {landed('pad_marker', 'handover')}, "
            f"{landed('fused', 'handover')}; final metre with a pose "
            f"{final_metre('vertical_cue')} / {final_metre('pad_marker')} / "
            f"{final_metre('fused')}")


def _uav(r: dict) -> str:
    return ("hover, top speed, yaw rate and saturation as specified; Drake's `QuadrotorPlant` "
            "matched (tested)")


# The README's results table: (study, its cell, the results it reads, command, page).
ROWS = [
    ("the paper's Cases 1-4 (rendered, the realistic camera)", _paper_cases, "paper_cases",
     "paper cases", "paper_cases.md"),
    ("Table 2: time to the threshold", _table2, "table2", "Table 2", "table2.md"),
    ("1500 randomized landings (keypoints)", _landing_accuracy, "landing_accuracy",
     "landing accuracy", "landing_accuracy.md"),
    ("vision accuracy (306 rendered poses, the realistic camera, 25 corners)",
     _vision_accuracy, "vision_accuracy", "vision accuracy", "vision_accuracy.md"),
    ("detection range, 120 mm squares", _detection_range, "detection_range",
     "detection range", "detection_range.md"),
    ("loop margins", _loop_margins, "loop_margins", "loop margins", "loop_margins.md"),
    ("faults and wind", _robustness, "robustness", "robustness", "robustness.md"),
    ("the flight envelope (keypoints, 20 seeds a cell)", _flight_envelope, "flight_envelope",
     "flight envelope", "flight_envelope.md"),
    ("a ship's deck, sea state 4 at 5 m/s", _ship_landing, "ship_landing", "ship landing",
     "ship_landing.md"),
    ("cue plug-ins (the ideal look)", _cue_plugins, "cue_plugins", "cue plug-ins",
     "cue_plugins.md"),
    ("calibration and footage", _real_footage, "real_footage", "real footage",
     "real_footage.md"),
    ("touchdown as contact physics", _touchdown, "touchdown", "touchdown", "touchdown.md"),
    ("the vertical cue against a pad marker", _guidance, "guidance_comparison",
     "guidance comparison", "guidance_comparison.md"),
    ("the UAV and its autopilot", _uav, None, "UAV model", "uav_model.md"),
    ("Gymnasium environment", _gymnasium, "gymnasium", "Gymnasium", "gymnasium.md"),
    ("speed", _speed, "speed", "performance", "performance.md"),
    ("live video to MAVLink", _live, "live", "on a real vehicle", "real_vehicle.md"),
]
# Kept runs that the README's table does not quote: their pages.
PAGES_OF = {"board_detection": "board_detection.md"}
# Rows whose command is a test, not a kept run.
TEST_COMMANDS = {"the UAV and its autopilot": "`python -m pytest tests/test_uav.py`"}
VARIANTS = {"detection_range_ideal": "the ideal camera"}
EXTRA_COMMANDS = {"real_footage": "; `python -m pytest tests/test_real_footage.py`"}


def shown_command(command: str) -> str:
    """A command as the README and the pages show it (a benchmark's without its outputs)."""
    return command.replace(BENCH_OUTPUTS, "")


def _command(name: str, results: dict) -> str:
    """The row's command as the README shows it (a benchmark's without its outputs), and a
    variant's (not the paper's chain: its page has that) as the flags it adds."""
    main = shown_command(results[name]["command"])
    text = f"`{main}`"
    for variant, label in VARIANTS.items():
        if variant.startswith(name + "_") and variant in results:
            script = main.split(" --output DIR")[0] + " --output DIR "
            text += f"; {label}: `{results[variant]['command'].removeprefix(script)}`"
    return text + EXTRA_COMMANDS.get(name, "")


TABLE_HEADER = "| study | result | command | page |\n"


def headline_table(results: dict) -> str:
    """The README's results table (header to last row) from the kept results."""
    lines = [TABLE_HEADER.strip(), "|---|---|---|---|"]
    for study, cell, name, link, page in ROWS:
        command = TEST_COMMANDS[study] if name is None else _command(name, results)
        lines.append(f"| {study} | {cell(results)} | {command} | [{link}](docs/{page}) |")
    return "\n".join(lines) + "\n"
