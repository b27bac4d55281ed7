"""OpenSim-style tools on whole trials: inverse kinematics, inverse dynamics, static optimization,
forward simulation."""

from .forward import run_forward
from .inverse_dynamics import InverseDynamicsSetup, lowpass_iir, pad_signal, run_inverse_dynamics
from .inverse_kinematics import IKTasks, run_inverse_kinematics
from .static_optimization import (
    Actuator,
    max_isometric_forces,
    read_actuators,
    run_static_optimization,
)

__all__ = [
    "Actuator",
    "IKTasks",
    "InverseDynamicsSetup",
    "lowpass_iir",
    "max_isometric_forces",
    "pad_signal",
    "read_actuators",
    "run_forward",
    "run_inverse_dynamics",
    "run_inverse_kinematics",
    "run_static_optimization",
]
