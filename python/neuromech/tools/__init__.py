"""OpenSim-style tools on whole trials: inverse dynamics (more to come: IK, static optimization)."""

from .inverse_dynamics import InverseDynamicsSetup, lowpass_iir, pad_signal, run_inverse_dynamics

__all__ = ["InverseDynamicsSetup", "lowpass_iir", "pad_signal", "run_inverse_dynamics"]
