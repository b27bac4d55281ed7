"""neuromech: musculoskeletal simulation and task-level control with a C++ core.

Reads OpenSim models (``.osim``) and data, computes the same kinematics and dynamics as OpenSim
on them, and runs faster. Units are SI; angles are radians inside the package and degrees only
at file I/O.

Quick start::

    import neuromech as nm
    model = nm.load_model("gait2392_thelen2003muscle.osim")
    q = model.default_q
    M = model.mass_matrix(q)

Analysis modules (pure Python; imported on first use so ``import neuromech`` stays fast):
``balance`` (single-leg balance platform), ``config`` (its controller configuration as a TOML
file), ``reference_trials`` (synthetic trials), ``emg`` (EMG
envelopes, onsets), ``surrogate`` (eq. 1 response surfaces), ``markers`` (synthetic and noisy
marker copies), ``tables`` (Tables I/II), ``plots`` (the paper's figures), ``experiment`` (the
balance experiment end to end: ``neuromech demo``), ``sweep`` (parameter sweeps on a process pool
or a Dask cluster), ``robustness`` (the balance platform on varied bodies: ``neuromech sweep``).
"""

from __future__ import annotations

from . import contact, control, default_model, io, tools  # noqa: E402  (submodules)
from ._core import (
    AllocatedController,
    BodyLoad,
    BodySpec,
    ContactForceSpec,
    ContactHalfSpaceSpec,
    ContactSet,
    ContactSpec,
    ContactSphereSpec,
    Controller,
    CoordinateSpec,
    DelayLine,
    FootSpheresPlacement,
    HuntCrossleyMaterial,
    HuntCrossleyParameters,
    JointPDController,
    JointSpec,
    MarkerSpec,
    Model,
    ModelSpec,
    MuscleDrivenClosedLoop,
    MuscleDrivenModel,
    PointTrackingSpringDamper,
    RawElementSpec,
    SimulationError,
    SmoothSphereHalfSpaceParameters,
    SupportSurface,
    TrapezoidalTranslation,
    add_foot_contact_spheres,
    read_contact_spec,
    read_osim,
    read_osim_string,
)
from .models import load_model, pose_from_dict, shared_data_dir
from .simulate import SimulationResult, default_step_budget, simulate

__version__ = "0.1.0"

# Submodules and names loaded on first access (PEP 562): SciPy and matplotlib cost seconds to import.
_LAZY_MODULES = (
    "balance",
    "config",
    "emg",
    "experiment",
    "markers",
    "plots",
    "reference_trials",
    "robustness",
    "surrogate",
    "sweep",
    "tables",
)
_LAZY_NAMES = {
    "Surrogate": "surrogate",
    "fit_surrogate": "surrogate",
    "load_surrogate": "surrogate",
}


def __getattr__(name: str):
    import importlib

    if name in _LAZY_MODULES:
        return importlib.import_module(f".{name}", __name__)
    if name in _LAZY_NAMES:
        return getattr(importlib.import_module(f".{_LAZY_NAMES[name]}", __name__), name)
    raise AttributeError(f"module 'neuromech' has no attribute '{name}'")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


__all__ = [
    "AllocatedController",
    "BodyLoad",
    "BodySpec",
    "PointTrackingSpringDamper",
    "ContactForceSpec",
    "ContactHalfSpaceSpec",
    "ContactSet",
    "ContactSpec",
    "ContactSphereSpec",
    "Controller",
    "DelayLine",
    "FootSpheresPlacement",
    "HuntCrossleyMaterial",
    "HuntCrossleyParameters",
    "JointPDController",
    "SimulationResult",
    "SmoothSphereHalfSpaceParameters",
    "SupportSurface",
    "TrapezoidalTranslation",
    "add_foot_contact_spheres",
    "contact",
    "read_contact_spec",
    "simulate",
    "default_step_budget",
    "CoordinateSpec",
    "JointSpec",
    "MarkerSpec",
    "Model",
    "ModelSpec",
    "MuscleDrivenClosedLoop",
    "MuscleDrivenModel",
    "RawElementSpec",
    "Surrogate",
    "default_model",
    "emg",
    "experiment",
    "fit_surrogate",
    "SimulationError",
    "control",
    "io",
    "load_surrogate",
    "load_model",
    "markers",
    "plots",
    "pose_from_dict",
    "read_osim",
    "read_osim_string",
    "shared_data_dir",
    "robustness",
    "surrogate",
    "sweep",
    "tables",
    "tools",
]
