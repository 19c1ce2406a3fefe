"""A non-editable install finds models/ and scenarios/ as package data, away from the tree,
and its compiled kernels."""

import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

CHECK = r"""
import json, sys
import drake_landing
from drake_landing.common import paths
scenario = drake_landing.load_scenario(paths.scenario_path(paths.DEFAULT_SCENARIO))
landing = drake_landing.build_landing_diagram(scenario)  # package://drake_landing_models/...
context = landing.diagram.CreateDefaultContext()
image = landing.diagram.GetOutputPort("color_image").Eval(context)
from drake_landing.common import compiled
print(json.dumps({"package": drake_landing.__file__, "models": str(paths.models_dir()),
                  "scenarios": sorted(p.name for p in paths.scenarios_dir().glob("*.yaml")),
                  "width": image.width(),
                  "kernels": {k: compiled.load(k).__file__ for k in compiled.KERNELS}}))
"""


@pytest.mark.slow
def test_non_editable_install_in_a_temporary_venv(tmp_path):
    venv = tmp_path / "venv"
    # Without pip or setuptools of its own: this environment's (the test extra's setuptools
    # and wheel) build the wheel, so that the build needs no download.
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    site_dir = Path(subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True).stdout.strip())
    # Reuse this environment's dependencies (drake is large) through a .pth file, but install
    # drake_landing itself from the source tree as a regular (non-editable) wheel.
    ours = [sysconfig.get_paths()["purelib"], *site.getsitepackages()]
    (site_dir / "_outer_deps.pth").write_text("\n".join(dict.fromkeys(ours)) + "\n")
    # From a copy: building a wheel in place leaves build/ in the checkout. Without the
    # checkout's built kernels: the wheel compiles its own.
    source = tmp_path / "source"
    shutil.copytree(REPO, source, ignore=shutil.ignore_patterns(
        ".git", "build", "runs", "*.egg-info", "__pycache__", ".*_cache", "*.so", "*.c"))
    # Unoptimised kernels (CFLAGS comes after Python's -O3): this checks the packaging, and
    # gcc -O0 takes half the time.
    env = {**os.environ, "CFLAGS": f"{os.environ.get('CFLAGS', '')} -O0".strip()}
    subprocess.run([python, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--no-build-isolation", "--no-index", str(source)],
                   check=True, timeout=600, env=env)
    run_dir = tmp_path / "elsewhere"
    run_dir.mkdir()
    proc = subprocess.run([python, "-c", CHECK], cwd=run_dir, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    import json
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    assert info["package"].startswith(str(site_dir)), info
    assert info["models"].startswith(str(site_dir)), info
    shipped = sorted(p.name for p in (REPO / "scenarios").glob("*.yaml"))
    assert "straight_0.5mps.yaml" in info["scenarios"] and info["scenarios"] == shipped
    assert info["width"] == 1280
    for name, path in info["kernels"].items():
        assert path.startswith(str(site_dir)) and path.endswith(".so"), (name, path)
