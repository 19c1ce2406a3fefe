"""The README's annotated scenario is the real schema with its real defaults."""

import re
from pathlib import Path

from drake_landing.scenario.loading import load_scenario, scenario_to_dict
from drake_landing.scenario.schema import Scenario

README = Path(__file__).resolve().parents[1] / "README.md"


def test_annotated_scenario_is_the_defaults():
    text = README.read_text()
    block = re.search(r"```yaml\n(.*?)```", text, re.S).group(1)
    documented = load_scenario(None, [block])  # Unknown keys or bad values would raise.
    assert scenario_to_dict(documented) == scenario_to_dict(Scenario())


def test_quickstart_is_the_two_lines():
    text = README.read_text()
    quick = re.search(r"## Quickstart.*?```\n(.*?)```", text, re.S).group(1).strip()
    assert quick.splitlines() == ['pip install -e ".[test]" && python -m drake_landing.simulate',
                                  "python -m pytest"]
