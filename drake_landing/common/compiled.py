"""The compiled kernels: Cython modules in pure-Python mode that ``pip install`` compiles.

Each kernel is a ``.py`` source (typed with Cython's pure-Python annotations) that the
build compiles to an extension module beside it (``setup.py``); Python's import system
prefers the extension. With ``DRAKE_LANDING_PURE_PYTHON=1`` in the environment (read when
a kernel is first loaded) the interpreter runs the sources instead: the same code without
the compiler, for debugging a kernel and for the tests that compare the two. A kernel that
was not compiled (no C compiler at install) runs as Python too, with one warning.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys
import warnings
from pathlib import Path
from types import ModuleType

PURE_PYTHON_ENV = "DRAKE_LANDING_PURE_PYTHON"
# Every kernel, as setup.py compiles them.
KERNELS = (
    "drake_landing.flight.kernel",
    "drake_landing.cue_pose.pose_kernel",
    "drake_landing.cue_pose.filter_kernel",
    "drake_landing.estimation.relative_state_kernel",
    "drake_landing.common.rng_kernel",
    "drake_landing.cues.saddle_kernel",
    "drake_landing.camera.keypoint_kernel",
    "drake_landing.touchdown.contact_kernel",
    "drake_landing.common.linalg_kernel",
    "drake_landing.vehicle.dynamics_kernel",
    "drake_landing.world.wind_kernel",
    "drake_landing.world.cue_mount_kernel",
    "drake_landing.monitor.touchdown_kernel",
)


def pure_python_requested() -> bool:
    """Whether DRAKE_LANDING_PURE_PYTHON asks for the kernels' sources."""
    return os.environ.get(PURE_PYTHON_ENV, "").strip() not in ("", "0")


def is_compiled(module: ModuleType) -> bool:
    """Whether a loaded kernel is its compiled extension."""
    return not str(getattr(module, "__file__", "")).endswith(".py")


def source_path(name: str) -> Path:
    """The ``.py`` source of a kernel module."""
    spec = importlib.util.find_spec(name)
    if spec is None or spec.origin is None:
        raise ImportError(f"no module named {name!r}")
    return Path(spec.origin).with_name(name.rsplit(".", 1)[-1] + ".py")


def load_source(name: str, as_name: str | None = None) -> ModuleType:
    """A kernel's source run by the interpreter, registered as ``as_name`` (default: the
    kernel's own name, so that the rest of the package uses it)."""
    as_name = as_name or name
    spec = importlib.util.spec_from_file_location(as_name, source_path(name))
    module = importlib.util.module_from_spec(spec)
    sys.modules[as_name] = module
    spec.loader.exec_module(module)
    return module


def shared_source(name: str) -> ModuleType:
    """The source of a kernel whose C functions other kernels cimport, run by the
    interpreter: what those kernels call when they run as Python (a compiled module does
    not offer its C functions to Python)."""
    as_name = name + "__source"
    return sys.modules.get(as_name) or load_source(name, as_name)


def load(name: str) -> ModuleType:
    """A kernel module: compiled, or its source (DRAKE_LANDING_PURE_PYTHON=1, or not built)."""
    module = sys.modules.get(name)
    if module is not None:
        return module
    if pure_python_requested():
        return load_source(name)
    module = importlib.import_module(name)
    if not is_compiled(module):
        warnings.warn(f"{name} is not compiled (reinstall with a C compiler: pip install "
                      "-e .): its pure-Python source runs, many times slower",
                      RuntimeWarning, stacklevel=2)
    return module
