"""The README is a user guide: its Quickstart is the two lines, its example scenario loads,
it stays under 20 KB, and every page and file it links to exists."""

import re
from pathlib import Path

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
