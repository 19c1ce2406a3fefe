"""Regenerates the docs that are made from the code: the scenario reference (from the
settings dataclasses) and the diagram's picture (from the real built Drake diagram).

    python docs/generate.py

Writes docs/scenario_reference.md, docs/diagram.dot and, where Graphviz's ``dot`` is
installed (Debian's graphviz package), docs/diagram.svg and docs/diagram.png. The tests fail
when the committed reference or DOT differ from what this writes (tests/test_docs.py).
"""

import shutil
import subprocess
import sys
from pathlib import Path

from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.scenario.reference import render_reference
from drake_landing.sim.diagram import build_landing_diagram
from drake_landing.sim.graphviz import readable_dot

DOCS = Path(__file__).resolve().parent


def diagram_dot() -> str:
    """The default scenario's diagram (the paper's Case 1, rendered camera), laid out to
    read: top to bottom, grouped by subpackage, the loggers folded."""
    scenario = load_scenario(paths.scenario_path(paths.DEFAULT_SCENARIO))
    return readable_dot(build_landing_diagram(scenario))


def main() -> int:
    (DOCS / "scenario_reference.md").write_text(render_reference())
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
