"""The documented Python API (``import drake_landing as dl``), the notebooks' use of it, and
the former flat module names still importing, with a DeprecationWarning."""

import ast
import importlib
import json
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import drake_landing as dl

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def test_every_exported_name_resolves_and_is_documented():
    for name in dl.__all__:
        value = getattr(dl, name)
        assert (getattr(value, "__doc__", None) or "").strip(), f"dl.{name} has no docstring"
        assert f"{name}" in dl.__doc__, f"dl.{name} is not in the package docstring"


def test_importing_the_package_is_cheap():
    """Names load on first use: ``import drake_landing`` does not import pydrake."""
    out = subprocess.run([sys.executable, "-c", "import sys, drake_landing; "
                          "print('pydrake' in sys.modules, 'cv2' in sys.modules)"],
                         capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


@pytest.mark.parametrize("path", sorted(NOTEBOOKS.glob("*.ipynb")), ids=lambda p: p.stem)
def test_the_notebooks_use_only_the_api(path):
    cells = [c for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code"]
    tree = ast.parse("\n".join("".join(c["source"]) for c in cells))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("drake_landing"):
                    assert (alias.name, alias.asname) == ("drake_landing", "dl"), alias.name
        elif isinstance(node, ast.ImportFrom):
            assert not (node.module or "").startswith("drake_landing"), node.module
        elif (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
              and node.value.id == "dl"):
            assert node.attr in dl.__all__, f"{path.name} uses dl.{node.attr}"


@pytest.mark.parametrize("former,name,home", [
    ("config", "load_scenario", "drake_landing.scenario.loading"),
    ("vision", "estimate_pose", "drake_landing.perception.pose"),
    ("vision", "detect_corners", "drake_landing.cues.corner_detection"),
    ("scheduled_pid", "PidSetup", "drake_landing.control.scheduled_pid"),
    ("plots", "read_log", "drake_landing.sim.figures"),
    ("loop_analysis", "nonlinear_forward_step", "drake_landing.loop.steps"),
])
def test_a_former_module_name_still_imports_with_a_warning(former, name, home):
    sys.modules.pop(f"drake_landing.{former}", None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        module = importlib.import_module(f"drake_landing.{former}")
    assert any(issubclass(w.category, DeprecationWarning) and f"drake_landing.{former}"
               in str(w.message) for w in caught)
    assert getattr(module, name) is getattr(importlib.import_module(home), name)


def test_the_command_modules_forward_what_they_held():
    from drake_landing import simulate
    with pytest.warns(DeprecationWarning, match=r"drake_landing\.simulate\.run is deprecated: "
                                                r"use drake_landing\.sim\.run\.run"):
        run = simulate.run
    from drake_landing.sim.run import run as new_run
    assert run is new_run
