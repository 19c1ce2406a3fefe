"""The README is a user guide: its Quickstart is the two lines, its example scenario loads,
it stays under 20 KB, and every page and file it links to exists."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from drake_landing.scenario.loading import load_scenario

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"


def test_quickstart_is_the_two_lines():
    text = README.read_text()
    quick = re.search(r"## Quickstart.*?```\n(.*?)```", text, re.S).group(1).strip()
    assert quick.splitlines() == ['pip install -e ".[test]" && python -m drake_landing.simulate',
                                  "python -m pytest"]


def test_the_example_scenario_loads():
    block = re.search(r"```yaml\n(.*?)```", README.read_text(), re.S).group(1)
    scenario = load_scenario(None, [block])  # unknown keys or bad values would raise
    assert (scenario.platform.speed_mps, scenario.landing.threshold_m) == (8.5, 0.05)


def test_it_is_a_guide_of_at_most_20_kb():
    assert README.stat().st_size <= 20 * 1024


def test_every_link_and_command_it_names_exists():
    text = README.read_text()
    for target in re.findall(r"\]\(([^)#]+)\)", text):
        if not target.startswith("http"):
            assert (REPO / target).exists(), target
    for script in re.findall(r"python ((?:analysis|benchmarks|docs)/\w+\.py)", text):
        assert (REPO / script).is_file(), script


def _generate():
    import importlib.util
    spec = importlib.util.spec_from_file_location("generate", REPO / "docs" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _quoted_run_lines(text: str) -> list[str]:
    return [line for line in text.splitlines()
            if line.startswith("straight_0.5mps.yaml: landed")]


def test_the_readme_quotes_the_default_commands_line_as_generated():
    """The sample line in the README and in docs/outputs.md is the one docs/generate.py
    recorded from the default command (only the real-time factor may differ)."""
    generate = _generate()
    recorded = json.loads(generate.DEFAULT_RUN.read_text())["line"]
    for page in (README, REPO / "docs" / "outputs.md"):
        quoted = _quoted_run_lines(page.read_text())
        assert quoted and all(generate.same_run_line(q, recorded) for q in quoted), (
            f"{page.name} quotes {quoted}, the default command prints {recorded!r}: run "
            "python docs/generate.py and quote its docs/results/simulate_default.json")


@pytest.mark.slow
def test_the_default_command_prints_the_recorded_line(tmp_path):
    """A fresh run of the Quickstart's command prints the recorded line, but for the
    real-time factor, and the folder it wrote."""
    generate = _generate()
    recorded = json.loads(generate.DEFAULT_RUN.read_text())
    proc = subprocess.run([sys.executable, "-m", "drake_landing.simulate", "--output",
                           str(tmp_path / "run"), "--no-figures"],
                          capture_output=True, text=True, timeout=300, check=True)
    line, folder = proc.stdout.splitlines()
    assert generate.same_run_line(line, recorded["line"]), (line, recorded["line"])
    assert folder == str(tmp_path / "run")


def _headlines():
    sys.path.insert(0, str(REPO / "docs"))
    import headlines
    return headlines


def _table(text: str, header: str) -> str:
    start = text.index(header)
    return text[start:text.index("\n\n", start) + 1]


def test_the_readme_results_are_the_kept_runs():
    """Every number of the README's results table is rendered from a command's own output
    kept in docs/results/ (python docs/generate.py --results NAME reruns one)."""
    headlines = _headlines()
    results = headlines.load_results()
    assert set(headlines.RUNS) <= set(results), sorted(set(headlines.RUNS) - set(results))
    for name, kept in results.items():
        if name in headlines.RUNS:
            assert kept["command"] == headlines.RUNS[name][0], name
    assert _table(README.read_text(), headlines.TABLE_HEADER) == \
        headlines.headline_table(results), "run python docs/generate.py"


def _words(text: str) -> str:
    return " ".join(text.replace("`", " ").split())


def _same_table(ours: list[str], shown: list[str]) -> bool:
    """Whether a page's table shows a run's: the same header, and rows' first cells that
    overlap (at least half of either's; a rerun may add or drop rows)."""
    if ours[0] != shown[0]:
        return False
    a, b = ({row.split("|")[1] for row in t[2:]} for t in (ours, shown))
    return 2 * len(a & b) >= min(len(a), len(b)) and bool(a & b)


def test_every_kept_run_is_the_command_of_its_page():
    """Each kept run's command is on its study's page, and each of the run's tables that the
    page shows (the same header, rows of the same first cells, or some added or dropped) is
    shown as the run wrote it."""
    headlines = _headlines()
    for name, kept in headlines.load_results().items():
        if name not in headlines.RUNS:
            continue
        page = headlines.page_of(name)
        text = (REPO / "docs" / page).read_text()
        command = headlines.shown_command(kept["command"])
        assert _words(command) in _words(text), (page, command)
        shown = headlines.tables(text)
        ours = headlines.tables(kept.get("markdown", ""))
        matched = [t for t in ours if any(_same_table(t, s) for s in shown)]
        assert matched or not ours, f"{page} shows none of {name}'s tables"
        for table in matched:
            assert table in shown, (f"{page} shows {name}'s table {table[0]} otherwise than "
                                    f"the run wrote it: python docs/generate.py --results "
                                    f"{name}")
