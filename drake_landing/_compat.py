"""The package's former flat module names, kept importable with a DeprecationWarning.

Until the package was arranged in one subpackage per block of the diagram, every module sat
directly in ``drake_landing/`` (``drake_landing.config``, ``drake_landing.vision``, ...).
Scripts that import those names keep working: each resolves to its new home, with one
warning naming it. This module imports nothing of the package at import time (it names
modules by string), so it sits outside the layers.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
import warnings

# A former module -> the module(s) that now hold its names, searched in order.
FORMER_MODULES: dict[str, tuple[str, ...]] = {
    "frames": ("common.frames",),
    "geometry_util": ("common.geometry_util",),
    "paths": ("common.paths",),
    "uav_dynamics": ("vehicle.dynamics",),
    "uav_plant": ("vehicle.plant",),
    "autopilot": ("vehicle.autopilot",),
    "uav_geometry": ("vehicle.geometry",),
    "cue_model": ("cues.model",),
    "platform_path": ("world.platform_path",),
    "sea_state": ("world.sea_state",),
    "platform_trajectory": ("world.platform_trajectory",),
    "platform_geometry": ("world.platform_geometry",),
    "world_geometry": ("world.ground",),
    "wind": ("world.wind",),
    "camera": ("perception.camera",),
    "window_camera": ("perception.window_camera",),
    "lens_distortion": ("perception.lens_distortion", "perception.lens"),
    "image_downsampler": ("perception.image_downsampler",),
    "gimbal_frame": ("perception.gimbal_frame",),
    "keypoint_camera": ("perception.keypoint_camera",),
    "camera_faults": ("perception.camera_faults",),
    "faults": ("perception.faults",),
    "frame_recorder": ("perception.frame_recorder",),
    "calibration": ("perception.calibration",),
    "pose_filter": ("perception.pose_filter",),
    "cue_pose_estimator": ("perception.cue_pose_estimator", "perception.cue_pose"),
    "vision": ("cues.corner_detection", "perception.pose", "perception.camera_model"),
    "pid": ("control.pid",),
    "scheduled_pid": ("control.scheduled_pid",),
    "flight_modes": ("control.flight_modes",),
    "flight_mode_selector": ("control.flight_mode_selector",),
    "landing_monitor": ("monitor.landing_monitor",),
    "config": ("scenario.loading", "scenario.schema", "scenario.validation",
               "common.settings", "common.constants", "vehicle.settings", "world.settings",
               "cues.settings", "perception.settings", "control.settings",
               "monitor.settings"),
    "diagram": ("sim.diagram",),
    "plots": ("sim.figures",),
    "worker_pool": ("sweeps.worker_pool",),
    "loop_analysis": ("loop.analysis", "loop.steps"),
    "loop_plots": ("loop.plots",),
    "vision_study": ("studies.vision",),
    "ship_study": ("studies.ship",),
    "footage_study": ("studies.footage",),
    "landing_study": ("studies.landing",),
    "board_views": ("studies.board_views",),
    # The command modules are still there (python -m drake_landing.simulate, ...): these
    # are where the rest of what they held went.
    "simulate": ("cli.simulate", "sim.run", "sim.log", "scenario.loading"),
    "monte_carlo": ("cli.monte_carlo", "sweeps.monte_carlo"),
    "calibrate": ("cli.calibrate",),
    "estimate": ("cli.estimate", "perception.footage"),
}
# Names that changed as well as moved.
RENAMED = {("estimate", "run"): "estimate_footage", ("simulate", "_write_log"): "write_log",
           ("config", "_require"): "require", ("config", "_positive"): "require_positive"}
# The cue plug-ins' former module became the package drake_landing.cues, which exports them.


def home(former: str, name: str) -> tuple[str, str]:
    """(module, attribute) where the name `name` of former module drake_landing.<former>
    now lives."""
    target = RENAMED.get((former, name), name)
    for module in FORMER_MODULES[former]:
        mod = importlib.import_module(f"drake_landing.{module}")
        if hasattr(mod, target):
            # A function or class: where it is defined, not where it is imported.
            defined = getattr(getattr(mod, target), "__module__", None) or ""
            if defined.startswith("drake_landing.") and defined in sys.modules:
                return defined, target
            return f"drake_landing.{module}", target
    raise AttributeError(f"module 'drake_landing.{former}' has no attribute {name!r}")


def resolve(former: str, name: str):
    """The object `name` of former module drake_landing.<former>, from its new home."""
    module, target = home(former, name)
    return getattr(sys.modules[module], target)


def _warn(former: str, name: str | None = None, stacklevel: int = 3) -> None:
    if name is not None:
        module, target = home(former, name)
        text = (f"drake_landing.{former}.{name} is deprecated: use {module}.{target}")
    else:
        homes = FORMER_MODULES[former]
        where = (" or ".join(f"drake_landing.{m}" for m in homes) if len(homes) <= 3 else
                 f"drake_landing.{homes[0]} and each block's settings module")
        text = f"drake_landing.{former} is deprecated: its names are in {where}"
    warnings.warn(text, DeprecationWarning, stacklevel=stacklevel)


def module_getattr(former: str):
    """A module __getattr__ for a command module that forwards its former names."""

    def __getattr__(name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        value = resolve(former, name)
        _warn(former, name)
        return value

    return __getattr__


class _FormerModule(types.ModuleType):
    def __getattr__(self, name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        return resolve(self.__dict__["_former"], name)


class _Loader(importlib.abc.Loader):
    def create_module(self, spec):
        module = _FormerModule(spec.name)
        module._former = spec.name.rsplit(".", 1)[1]
        return module

    def exec_module(self, module) -> None:
        _warn(module._former, stacklevel=8)


class FormerModuleFinder(importlib.abc.MetaPathFinder):
    """Finds drake_landing.<former> for the names in FORMER_MODULES that are no longer
    files."""

    def find_spec(self, fullname, path=None, target=None):
        prefix, _, name = fullname.rpartition(".")
        if prefix != "drake_landing" or name not in FORMER_MODULES:
            return None
        if name in ("simulate", "monte_carlo", "calibrate", "estimate"):
            return None  # real modules
        return importlib.machinery.ModuleSpec(fullname, _Loader())


def install() -> None:
    if not any(isinstance(f, FormerModuleFinder) for f in sys.meta_path):
        sys.meta_path.append(FormerModuleFinder())
