"""Task-space control: tasks, operational-space quantities (Khatib 1987), prioritized control
(Sentis & Khatib 2005) and support-consistent whole-body control (Sentis 2007; Sentis, Park &
Khatib 2010). The C++ core does the work; these names are re-exported from it.

Example (19-DoF gait2392 standing on the right foot)::

    import neuromech as nm
    from neuromech import control
    model = nm.load_model(path, lock=["hip_rotation_r", "hip_rotation_l", "mtp_angle_r", "mtp_angle_l"])
    tasks = [control.ComTask(model), control.StationTask(model, "calcn_l", [0.1, 0, 0]),
             control.OrientationTask(model, "torso")]
    ctrl = control.SupportConsistentControl(model, [("calcn_r", [0, -0.01, 0]), ...], tasks)
    tau = ctrl.compute(q, u, [a_com, a_foot, a_torso])
"""

from __future__ import annotations

from ._core import (
    AngularMomentumTask,
    ComTask,
    OrientationTask,
    PostureTask,
    PrioritizedControl,
    StationTask,
    SupportConsistentControl,
    Task,
    floating_base_dofs,
    operational_space,
    orientation_error,
    psd_inverse,
)

__all__ = [
    "AngularMomentumTask",
    "ComTask",
    "OrientationTask",
    "PostureTask",
    "PrioritizedControl",
    "StationTask",
    "SupportConsistentControl",
    "Task",
    "floating_base_dofs",
    "operational_space",
    "orientation_error",
    "psd_inverse",
]
