"""OpenSim-style tools on whole trials: inverse kinematics, inverse dynamics (static optimization to come)."""

from .inverse_dynamics import InverseDynamicsSetup, lowpass_iir, pad_signal, run_inverse_dynamics
from .inverse_kinematics import IKTasks, run_inverse_kinematics

__all__ = [
    "IKTasks",
    "InverseDynamicsSetup",
    "lowpass_iir",
    "pad_signal",
    "run_inverse_dynamics",
    "run_inverse_kinematics",
]
