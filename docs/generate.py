"""Regenerates the docs that are made from the code: the scenario reference (from the
settings dataclasses), the API reference's page, the diagram's picture (from the real
built Drake diagram) and the default command's printed line.

    python docs/generate.py [--figures [PAGE ...] | --results [NAME ...]]

Writes docs/results/simulate_default.json (the default command's printed line and
outcome, which the README quotes), docs/scenario_reference.md, docs/api.md (the API
reference's page), docs/diagram.dot and, where Graphviz's ``dot`` is installed (Debian's
graphviz package), docs/diagram.svg and docs/diagram.png. The tests fail when what is
committed differs from what this writes (tests/test_docs.py, tests/test_readme.py).
With ``--figures`` it first runs each study's short mode (about 10 min; or only the given
pages' studies, e.g. ``--figures loop_margins``) and keeps the figures its page shows,
small, in docs/figures/ with docs/figures/manifest.json naming the command that drew each.
With ``--results`` it runs the commands whose results the README's results table quotes
(about 70 min; or only the named ones, docs/headlines.py's ``RUNS``), keeps what each wrote
as docs/results/<NAME>.json and rewrites that table from them; without, it rewrites the
table from the kept files.
"""

import importlib
import inspect
import json
import pkgutil
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.scenario.reference import render_reference
from drake_landing.sim.diagram import build_landing_diagram
from drake_landing.sim.graphviz import readable_dot

sys.path.insert(0, str(Path(__file__).resolve().parent))
import headlines  # noqa: E402  (docs/headlines.py)

DOCS = Path(__file__).resolve().parent


def diagram_dot() -> str:
    """The default scenario's diagram (the paper's Case 1, rendered camera), laid out to
    read: top to bottom, grouped by subpackage, the loggers folded."""
    scenario = load_scenario(paths.scenario_path(paths.DEFAULT_SCENARIO))
    return readable_dot(build_landing_diagram(scenario))


def leaf_systems() -> list[str]:
    """Every LeafSystem class the package defines, dotted, in module order."""
    from pydrake.systems.framework import LeafSystem

    import drake_landing
    found = []
    for info in pkgutil.walk_packages(drake_landing.__path__, "drake_landing."):
        if info.name.rsplit(".", 1)[-1].startswith("_") or info.name.endswith("_kernel"):
            continue
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            # (a scalar-templated system once: its float instantiation, not the alias)
            if (inspect.isclass(value) and issubclass(value, LeafSystem)
                    and value.__module__ == info.name and not name.startswith("_")
                    and value.__name__ == name):
                found.append(f"{info.name}.{name}")
    return found


def api_reference() -> str:
    """docs/api.md: the public API (``import drake_landing as dl``) and every LeafSystem,
    from their docstrings (Sphinx's autodoc; the ports blocks rendered)."""
    import drake_landing
    lines = ["# API reference", "",
             "Generated from the docstrings by `python docs/generate.py`; the site: "
             "`python -m sphinx -b html docs DIR`.", "",
             "## The public API", "",
             "`import drake_landing as dl`: each name below is `dl.<name>`.", "",
             "```{eval-rst}", ".. automodule:: drake_landing", ""]
    for public in sorted(drake_landing._API):
        module, attribute = drake_landing._API[public]
        target = module + (f".{attribute}" if attribute else "")
        value = getattr(drake_landing, public)
        kind = ("automodule" if attribute is None else "autoclass" if inspect.isclass(value)
                else "autofunction")
        lines += [f".. {kind}:: {target}", ""]
    lines += ["```", "", "## The systems", "",
              "Every `LeafSystem` of the package, its ports in the block at the top.", "",
              "```{eval-rst}"]
    for system in leaf_systems():
        lines += [f".. autoclass:: {system}", "   :no-members:", ""]
    lines += ["```", ""]
    return "\n".join(lines)


DEFAULT_RUN = DOCS / "results" / "simulate_default.json"
RUN_LINE = re.compile(r"^(?P<line>.*; real-time factor )(?P<rtf>[0-9.]+|inf)$")


def default_run() -> dict:
    """The default command on a fresh process (``python -m drake_landing.simulate``, the
    figures left out): the line it prints and its result's headline numbers."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run([sys.executable, "-m", "drake_landing.simulate", "--no-figures",
                               "--output", tmp], capture_output=True, text=True, check=True)
        result = json.loads((Path(tmp) / "result.json").read_text())
    keys = ("landed", "touchdown_surface", "landing_error_m", "landing_error_forward_m",
            "landing_error_side_m", "time_to_threshold_s", "touchdown_time_s")
    return {"command": "python -m drake_landing.simulate", "line": proc.stdout.splitlines()[0],
            **{k: result[k] for k in keys}}


def same_run_line(a: str, b: str) -> bool:
    """Two printed lines of the default command equal but for the real-time factor."""
    ma, mb = RUN_LINE.match(a), RUN_LINE.match(b)
    return bool(ma and mb and ma["line"] == mb["line"])


FIGURES_DIR = DOCS / "figures"
MAX_FIGURE_BYTES = 150_000
MAX_FIGURE_PX = 1000  # wide: a page's width
# Each study page's figures: (page, the study's command (its page's, or a short mode of the
# longer studies), [(the file the command writes, the figure's name under docs/figures/)]).
# DIR is a temporary folder.
FIGURES = [
    ("loop_margins.md", "python analysis/frequency_response.py --output DIR --no-validation",
     [("bode_pitch.png", "loop_margins_bode_pitch.png"),
      ("nyquist_pitch.png", "loop_margins_nyquist_pitch.png")]),
    ("flight_envelope.md", "python analysis/flight_envelope.py --output DIR --runs-per-cell 3",
     [("envelope.png", "flight_envelope.png")]),
    ("ship_landing.md", "python analysis/ship_landing.py --output DIR --runs 5",
     [("safe_rate.png", "ship_landing_safe_rate.png"),
      ("deck_motion.png", "ship_landing_deck_motion.png")]),
    ("ship_landing.md", "python analysis/deck_prediction.py --output DIR --seeds 2",
     [("deck_prediction.png", "ship_landing_deck_prediction.png")]),
    ("ship_landing.md", "python analysis/ship_timeline.py --output DIR",
     [("ship_timeline.png", "ship_landing_timeline.png")]),
    ("landing_accuracy.md", "python analysis/landing_accuracy.py --output DIR --per-cell 5",
     [("landing_points_5cm.png", "landing_accuracy_points_5cm.png"),
      ("relative_distance.png", "landing_accuracy_relative_distance.png")]),
    ("vision_accuracy.md", "python analysis/vision_validation.py --output DIR --poses 60",
     [("approach.png", "vision_accuracy_approach.png")]),
    ("table2.md", "python analysis/landing_table.py --output DIR --seeds 3",
     [("time_to_threshold.png", "table2_time_to_threshold.png")]),
    ("detection_range.md",
     "python analysis/detection_range.py --output DIR --heights 540 720 1080",
     [("detection_range.png", "detection_range.png")]),
    ("cue_plugins.md", "python analysis/cue_comparison.py --output DIR --set "
                       "'camera.realism: ideal'",
     [("cue_errors.png", "cue_plugins_errors.png")]),
    ("robustness.md", "python analysis/robustness.py --output DIR --runs 3 --wind-runs 5 "
                      "--rendered-runs 1 --vision-frames 0 --set 'cue.outer_corners: false' "
                      "--set 'camera.realism: ideal'",
     [("robustness.png", "robustness_success.png")]),
    ("real_footage.md", "python analysis/real_footage.py --output DIR --set "
                        "'camera.realism: ideal'",
     [("footage_errors.png", "real_footage_errors.png")]),
    ("board_detection.md", "python analysis/board_detection.py --output DIR",
     [("detection_rates.png", "board_detection_rates.png")]),
    ("touchdown.md", "python analysis/touchdown.py --output DIR --seeds 1 --scenario-runs 0",
     [("touchdown.png", "touchdown_ss5.png")]),
    ("guidance_comparison.md",
     "python analysis/guidance_comparison.py --output DIR --rendered-runs 0",
     [("guidance_comparison.png", "guidance_comparison.png")]),
    ("paper_cases.md", "python analysis/tracking_cases.py --output DIR",
     [("s_pattern_1mps/trajectory_top.png", "paper_cases_s_pattern_top.png"),
      ("circle_1mps/relative_distances.png", "paper_cases_circle_distances.png")]),
]


def small_png(source: Path, target: Path) -> None:
    """The figure at most MAX_FIGURE_PX wide, in a 256-colour palette (a plot's few
    colours): under MAX_FIGURE_BYTES."""
    from PIL import Image
    with Image.open(source) as image:
        image = image.convert("RGB")
        image.thumbnail((MAX_FIGURE_PX, MAX_FIGURE_PX * 4), Image.Resampling.LANCZOS)
        image.quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(
            target, optimize=True)
    if target.stat().st_size > MAX_FIGURE_BYTES:
        raise SystemExit(f"{target.name}: {target.stat().st_size} bytes, over "
                         f"{MAX_FIGURE_BYTES}")


def study_figures(only: list[str] | None = None) -> None:
    """Runs each study's short mode and keeps the figures its page shows, with
    docs/figures/manifest.json saying which command wrote each (a test checks them)."""
    FIGURES_DIR.mkdir(exist_ok=True)
    manifest_path = FIGURES_DIR / "manifest.json"
    manifest = json.loads(manifest_path.read_text()) if manifest_path.exists() else {}
    for page, command, figures in FIGURES:
        if only and page.removesuffix(".md") not in only:
            continue
        with tempfile.TemporaryDirectory() as tmp:
            run_command(command, tmp)
            for source, name in figures:
                small_png(Path(tmp) / source, FIGURES_DIR / name)
                manifest[name] = {"page": page, "command": command, "writes": source}
        manifest_path.write_text(json.dumps(dict(sorted(manifest.items())), indent=2) + "\n")


def run_command(command: str, tmp: str) -> None:
    """One study's or benchmark's command, from the repository root, DIR as ``tmp``."""
    args = [sys.executable if a == "python" else a.replace("DIR", tmp)
            for a in shlex.split(command)]
    print(command, file=sys.stderr, flush=True)
    subprocess.run(args, cwd=DOCS.parent, check=True, stdout=subprocess.DEVNULL)


def study_results(only: list[str]) -> None:
    """Runs the commands the README's headline results quote (all, or the named ones) and
    keeps the JSON and the Markdown each writes as docs/results/<name>.json."""
    unknown = sorted(set(only) - set(headlines.RUNS))
    if unknown:
        raise SystemExit(f"--results: unknown {', '.join(unknown)} "
                         f"(known: {', '.join(headlines.RUNS)})")
    for name, (command, writes, markdown) in headlines.RUNS.items():
        if only and name not in only:
            continue
        with tempfile.TemporaryDirectory() as tmp:
            run_command(command, tmp)
            kept = {"command": command, "result": json.loads((Path(tmp) / writes).read_text())}
            if markdown:
                kept["markdown"] = (Path(tmp) / markdown).read_text()
        (headlines.RESULTS_DIR / f"{name}.json").write_text(json.dumps(kept, indent=1) + "\n")


def _cells(rows: list[str]) -> list[str]:
    return [cell.strip() for row in rows for cell in row.strip("|").split("|")]


def page_with_tables(page: str, markdown: str) -> str:
    """The page with each table of a run's Markdown in place of the page's table of the same
    header and rows' first cells that shares the most cells with it (a page may show several
    runs' tables of one form). A run's table that gained or lost rows replaces the page's
    table of its header whose rows' first cells overlap it most. A table the page does not
    show is left out."""
    lines = page.splitlines()
    for table in headlines.tables(markdown):
        best = _same_form(lines, table) or _same_header(lines, table)
        if best:
            lines[best[0]:best[1]] = table
    return "\n".join(lines) + "\n"


def _same_form(lines: list[str], table: list[str]):
    """The span of the page's table of the table's form that shares most cells with it."""
    best, best_score = None, -1.0
    for start, stop in headlines.table_spans(lines):
        shown = lines[start:stop]
        if headlines.table_form(shown) != headlines.table_form(table):
            continue
        a, b = _cells(shown), _cells(table)
        score = sum(x == y for x, y in zip(a, b)) / max(len(a), len(b))
        if score > best_score:
            best, best_score = (start, stop), score
    return best


def _same_header(lines: list[str], table: list[str]):
    """The span of the page's table of the table's header whose rows' first cells overlap
    the table's most (at least half of either's), or None."""
    keys = set(headlines.table_form(table)[1][2:])
    best, best_overlap = None, 0
    for start, stop in headlines.table_spans(lines):
        shown = lines[start:stop]
        if shown[0] != table[0]:
            continue
        shown_keys = set(headlines.table_form(shown)[1][2:])
        overlap = len(keys & shown_keys)
        if 2 * overlap >= min(len(keys), len(shown_keys)) and overlap > best_overlap:
            best, best_overlap = (start, stop), overlap
    return best


def update_pages(results: dict) -> None:
    """Puts each kept run's tables on its study's page."""
    for name, kept in results.items():
        if name not in headlines.RUNS or "markdown" not in kept:
            continue
        page = DOCS / headlines.page_of(name)
        page.write_text(page_with_tables(page.read_text(), kept["markdown"]))


def readme_with_headlines(readme: str, results: dict) -> str:
    """The README with its results table (from the header line to the first blank line)
    rendered from the kept results."""
    start = readme.index(headlines.TABLE_HEADER)
    end = readme.index("\n\n", start) + 1
    return readme[:start] + headlines.headline_table(results) + readme[end:]


def write_readme_table() -> int:
    """Rewrites the README's results table from the kept results; 1 if one is missing."""
    results = headlines.load_results()
    missing = sorted(set(headlines.RUNS) - set(results))
    if missing:
        print(f"README's results table not rewritten: no kept run of {', '.join(missing)} "
              "(python docs/generate.py --results NAME)", file=sys.stderr)
        return 1
    readme = DOCS.parent / "README.md"
    readme.write_text(readme_with_headlines(readme.read_text(), results))
    return 0


def main() -> int:
    args = sys.argv[1:]
    if "--results" in args:
        study_results(args[args.index("--results") + 1:])
        update_pages(headlines.load_results())
        return write_readme_table()
    if write_readme_table():
        return 1
    if "--figures" in args:
        study_figures(args[args.index("--figures") + 1:])
    DEFAULT_RUN.parent.mkdir(exist_ok=True)
    DEFAULT_RUN.write_text(json.dumps(default_run(), indent=2) + "\n")
    (DOCS / "scenario_reference.md").write_text(render_reference())
    (DOCS / "api.md").write_text(api_reference())
    dot_file = DOCS / "diagram.dot"
    dot_file.write_text(diagram_dot())
    dot = shutil.which("dot")
    if dot is None:
        print("Graphviz's dot is not installed: docs/diagram.svg and .png not redrawn",
              file=sys.stderr)
        return 0
    subprocess.run([dot, "-Tsvg", str(dot_file), "-o", str(DOCS / "diagram.svg")], check=True)
    subprocess.run([dot, "-Tpng", "-Gdpi=72", str(dot_file), "-o", str(DOCS / "diagram.png")],
                   check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
