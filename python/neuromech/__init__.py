"""neuromech: musculoskeletal simulation and task-level control with a C++ core.

Reads OpenSim models (``.osim``) and data, computes the same kinematics and dynamics as OpenSim
on them, and runs faster. Units are SI; angles are radians inside the package and degrees only
at file I/O.

Quick start::

    import neuromech as nm
    model = nm.load_model("gait2392_thelen2003muscle.osim")
    q = model.default_q
    M = model.mass_matrix(q)
"""

from __future__ import annotations

from . import control, io, tools  # noqa: E402  (submodules: control, data files, tools)
from ._core import (
    BodySpec,
    CoordinateSpec,
    JointSpec,
    MarkerSpec,
    Model,
    ModelSpec,
    RawElementSpec,
    read_osim,
    read_osim_string,
)
from .models import load_model, pose_from_dict, shared_data_dir

__version__ = "0.1.0"

__all__ = [
    "BodySpec",
    "CoordinateSpec",
    "JointSpec",
    "MarkerSpec",
    "Model",
    "ModelSpec",
    "RawElementSpec",
    "control",
    "io",
    "load_model",
    "pose_from_dict",
    "read_osim",
    "read_osim_string",
    "shared_data_dir",
    "tools",
]
