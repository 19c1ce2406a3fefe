"""Builds the compiled kernels (drake_landing.common.compiled.KERNELS): Cython compiles
each pure-Python-mode source to an extension module beside it. Everything else is in
pyproject.toml."""

import os

from Cython.Build import cythonize
from setuptools import Extension, setup

# drake_landing.common.compiled.KERNELS (not imported here: the build environment has only
# setuptools and Cython).
KERNELS = [
    "drake_landing/flight/kernel.py",
    "drake_landing/cue_pose/pose_kernel.py",
    "drake_landing/cue_pose/filter_kernel.py",
    "drake_landing/estimation/relative_state_kernel.py",
    "drake_landing/common/rng_kernel.py",
    "drake_landing/cues/saddle_kernel.py",
    "drake_landing/camera/keypoint_kernel.py",
    "drake_landing/touchdown/contact_kernel.py",
    # cimported: the linear algebra by the pose, filter and relative-state kernels, the
    # UAV's, the wind's and the touchdown's equations by the flight, the cue mount by the
    # keypoint camera
    "drake_landing/common/linalg_kernel.py",
    "drake_landing/vehicle/dynamics_kernel.py",
    "drake_landing/world/wind_kernel.py",
    "drake_landing/world/cue_mount_kernel.py",
    "drake_landing/monitor/touchdown_kernel.py",
]

# optional: without a C compiler the install still succeeds and the sources run as Python.
# Without debug information (gcc, clang): a third off each kernel's compile.
flags = [] if os.name == "nt" else ["-g0"]
extensions = [Extension(path[:-3].replace("/", "."), [path], optional=True,
                        extra_compile_args=flags) for path in KERNELS]
# Compiled in parallel, one a core (CI's install is most of its compile time).
setup(ext_modules=cythonize(extensions, language_level=3, quiet=True,
                            nthreads=os.cpu_count() or 1),
      options={"build_ext": {"parallel": os.cpu_count() or 1}})
