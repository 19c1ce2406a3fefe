"""Where the package's shipped data lives, from a source tree and from an installed wheel.

``models/`` and ``scenarios/`` sit at the repository root and are installed as package data
inside the package, ``drake_landing/models`` and ``drake_landing/scenarios`` (see
pyproject.toml).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pydrake.multibody.parsing import PackageMap

MODELS_PACKAGE = "drake_landing_models"  # The name in models/package.xml.
DEFAULT_SCENARIO = "straight_0.5mps.yaml"


def _resource_dir(name: str) -> Path:
    package_dir = Path(__file__).resolve().parents[1]  # drake_landing/
    # Installed: package data beside the modules. Source tree (e.g. `python -m pytest` at
    # the root, or an editable install): the folder at the repository root.
    for candidate in (package_dir / name, package_dir.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"drake_landing's {name}/ folder was not installed "
                            f"(looked in {package_dir} and {package_dir.parent})")


def models_dir() -> Path:
    """The models/ folder (SDF, OBJ, PNG, package.xml)."""
    return _resource_dir("models")


MODEL_FILES = ("package.xml", "cue_board.obj", "cue_board.mtl", "cue_checkerboard_4x4.png",
               "distractor_board.obj", "distractor_board.mtl",
               "distractor_checkerboard_5x5.png", "cue_aruco_board.obj", "cue_aruco_board.mtl",
               "cue_aruco_2x2.png")


def missing_model_files() -> list[str]:
    """The model files the scene needs that are not installed (empty when all are)."""
    try:
        folder = models_dir()
    except FileNotFoundError:
        return list(MODEL_FILES)
    return [name for name in MODEL_FILES if not (folder / name).is_file()]


def scenarios_dir() -> Path:
    """The shipped scenarios/ folder."""
    return _resource_dir("scenarios")


def scenario_path(name: str) -> Path:
    """A shipped scenario by file name (``straight_2mps.yaml``) or stem (``straight_2mps``)."""
    path = scenarios_dir() / (name if name.endswith(".yaml") else name + ".yaml")
    if not path.is_file():
        known = ", ".join(sorted(p.name for p in scenarios_dir().glob("*.yaml")))
        raise FileNotFoundError(f"no shipped scenario {name!r} (known: {known})")
    return path


@functools.cache
def _package_map() -> PackageMap:
    from pydrake.multibody.parsing import PackageMap  # Drake's, on first use (start-up)
    package_map = PackageMap()
    package_map.AddPackageXml(str(models_dir() / "package.xml"))
    return package_map


def package_map() -> PackageMap:
    """A PackageMap that knows ``package://drake_landing_models/...``."""
    return _package_map()


def resolve_model_url(url: str) -> str:
    """``package://drake_landing_models/cue_board.obj`` -> an absolute file path."""
    return package_map().ResolveUrl(url)
