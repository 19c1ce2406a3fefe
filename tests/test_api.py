"""The documented Python API (``import drake_landing as dl``): each name the definition
itself under its own name, cheap to import; and the notebooks' use of it."""

import ast
import importlib
import json
import subprocess
import sys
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


def test_each_name_is_its_definition_under_its_own_name():
    """Plain re-exports: a function or class is the one its module defines, by its name
    (no alias table); a module is the module itself."""
    import types
    for name in dl.__all__:
        value = getattr(dl, name)
        if isinstance(value, types.ModuleType):
            assert value is sys.modules[value.__name__]
            continue
        assert value.__name__ == name, f"dl.{name} is {value.__module__}.{value.__name__}"
        assert getattr(importlib.import_module(value.__module__), name) is value



def test_the_setups_former_fields_still_read_with_a_warning():
    """PidSetup's and RelativeStateSetup's former fields read where each now lives."""
    scenario = dl.load_scenario(None)
    pid, filt = dl.PidSetup.from_scenario(scenario), dl.RelativeStateSetup.from_scenario(scenario)
    for setup, old, new in ((pid, "pitch", pid.pitch_schedule),
                            (pid, "approach_speed_mps", scenario.controller.approach_speed_mps),
                            (filt, "coast_s", scenario.kalman.coast_s),
                            (filt, "min_updates", scenario.kalman.min_updates)):
        with pytest.warns(FutureWarning, match=old):
            assert getattr(setup, old) == new
