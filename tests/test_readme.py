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
