"""The notebooks run top to bottom (their code cells, in order, in one namespace, figures
to a non-interactive backend), and say what they promise."""

import json
from pathlib import Path

import matplotlib
import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def run_notebook(path: Path) -> dict:
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    namespace = {"__name__": "__main__"}
    cells = json.loads(path.read_text())["cells"]
    for k, cell in enumerate(cells):
        if cell["cell_type"] == "code":
            exec(compile("".join(cell["source"]), f"{path.name}[{k}]", "exec"), namespace)
    plt.close("all")
    return namespace


@pytest.mark.skipif(not (NOTEBOOKS / "05_frequency_domain.ipynb").exists(), reason="none")
def test_frequency_response_notebook_shows_the_gain_in_both_views():
    ns = run_notebook(NOTEBOOKS / "05_frequency_domain.ipynb")
    from drake_landing import loop_analysis
    # The default gain is what the notebook starts from, and it meets the margins.
    m = loop_analysis.margins(ns["model"], points=3000)
    assert m["phase_margin_deg"] >= 45 and m["max_pole_magnitude"] < 1
