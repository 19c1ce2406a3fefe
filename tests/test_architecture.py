"""The package's shape: one subpackage per block, dependencies one way (import-linter's
contracts in pyproject.toml), each block saying what it is and what it may import, and no
module over 500 lines without a reason at its top."""

import ast
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "drake_landing"
MAX_LINES = 500


def _layers() -> list[list[str]]:
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["importlinter"]
    contract = next(c for c in config["contracts"] if c["type"] == "layers")
    return [[name.strip() for name in layer.replace(":", "|").split("|")]
            for layer in contract["layers"]]


def _lint(root: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", "import sys; from importlinter.cli import lint_imports; "
         "sys.exit(lint_imports(no_cache=True, no_logo=True))"],
        cwd=root, capture_output=True, text=True, timeout=300,
        env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"})


def test_the_import_contracts_hold():
    proc = _lint(REPO)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "2 kept, 0 broken" in proc.stdout


@pytest.mark.parametrize("importer,imported", [
    ("common/frames.py", "drake_landing.sim.diagram"),         # a helper importing upwards
    ("cue_pose/pose.py", "drake_landing.cue_pose.estimator"),  # a pure core
])
@pytest.mark.slow
def test_an_import_against_the_direction_breaks_them(tmp_path, importer, imported):
    shutil.copytree(PACKAGE, tmp_path / "drake_landing",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / "pyproject.toml", tmp_path)
    module = tmp_path / "drake_landing" / importer
    module.write_text(module.read_text() + f"\nimport {imported}  # noqa\n")
    proc = _lint(tmp_path)
    assert proc.returncode != 0 and "BROKEN" in proc.stdout, proc.stdout


def test_every_block_is_a_layer_and_says_what_it_may_import():
    layers = _layers()
    blocks = [p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()]
    rank = {name: i for i, layer in enumerate(layers) for name in layer}
    for block in blocks:
        assert block in rank, f"{block} is not in the layers contract"
        doc = ast.get_docstring(ast.parse((PACKAGE / block / "__init__.py").read_text()))
        assert doc and len(doc.splitlines()[0]) > 20, f"{block}: no docstring saying what it is"
        may = [line for line in doc.split("\n\n") if line.startswith("May import:")]
        assert may, f"{block}: its docstring does not say what it may import"
        named = [w.strip(",.") for w in may[0].split() if w.count(".") >= 1
                 and w.startswith("drake_landing.") and len(w.strip(",.").split(".")) == 2]
        for other in named:
            assert rank[other.split(".")[1]] > rank[block], (
                f"{block} says it may import {other}, a layer above or beside it")


def test_no_module_over_500_lines_without_a_reason():
    for path in PACKAGE.rglob("*.py"):
        lines = path.read_text().count("\n")
        if lines > MAX_LINES:
            doc = ast.get_docstring(ast.parse(path.read_text())) or ""
            assert "Size:" in doc, (f"{path.relative_to(REPO)} has {lines} lines and no "
                                    "'Size:' reason in its docstring")


MAX_FUNCTION_LINES = 80


def test_no_function_over_80_lines():
    """A function fits on a screen, the compiled kernels' included (split into C helper
    functions, which cost next to nothing to call)."""
    long = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    long.append(f"{path.relative_to(REPO)}:{node.lineno} {node.name} "
                                f"({lines} lines)")
    assert not long, "functions over 80 lines:\n" + "\n".join(long)


def test_settings_flow_into_their_blocks_without_copies():
    """Each block's parameters hold their scenario section as it is and add only what they
    derive: none of their fields repeats one of the section's, so a new setting is one
    section field plus its use."""
    import dataclasses

    from drake_landing.control.flight_modes import ModeParams
    from drake_landing.control.scheduled_pid import PidSetup
    from drake_landing.control.settings import ControllerConfig
    from drake_landing.cue_pose.estimator import EstimatorSetup
    from drake_landing.cue_pose.settings import EstimatorConfig
    from drake_landing.estimation.relative_state import KfParams
    from drake_landing.estimation.relative_state_estimator import RelativeStateSetup
    from drake_landing.estimation.settings import KalmanConfig
    from drake_landing.scenario.loading import load_scenario
    scenario = load_scenario(None)
    for params, section, name in (
            (ModeParams.from_scenario(scenario), ControllerConfig, "controller"),
            (PidSetup.from_scenario(scenario), ControllerConfig, "controller"),
            (RelativeStateSetup.from_scenario(scenario).kf, KalmanConfig, "kalman"),
            (RelativeStateSetup.from_scenario(scenario), KalmanConfig, "kalman"),
            (EstimatorSetup.from_scenario(scenario, np.eye(3)), EstimatorConfig, "estimator")):
        copied = {f.name for f in dataclasses.fields(params)} & {
            f.name for f in dataclasses.fields(section)}
        assert not copied, f"{type(params).__name__} copies {sorted(copied)}"
        assert getattr(params, name) is getattr(scenario, name)
    assert {f.name for f in dataclasses.fields(KfParams)} & {
        f.name for f in dataclasses.fields(KalmanConfig)} == set()
