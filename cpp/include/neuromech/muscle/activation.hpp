#pragma once
/// @file activation.hpp
/// Activation dynamics of the muscle models: the rate of change of activation a (dimensionless,
/// in [0, 1]) driven by the neural excitation u (dimensionless, in [0, 1]). Pure functions.

namespace neuromech {

/// Clamps activation to [minimumActivation, 1], as OpenSim's activation models do.
inline double clampActivation(double activation, double minimumActivation) {
    return activation < minimumActivation ? minimumActivation
                                          : (activation > 1.0 ? 1.0 : activation);
}

/// First-order activation dynamics with activation-dependent time constants, as OpenSim's
/// MuscleFirstOrderActivationDynamicModel (used by Thelen2003Muscle and
/// Millard2012EquilibriumMuscle):
///   a_c = clamp(a, a_min, 1),
///   tau = tau_act (0.5 + 1.5 a_c)   if u > a_c (activation),
///         tau_deact / (0.5 + 1.5 a_c) otherwise (deactivation),
///   da/dt = (u - a_c) / tau   [1/s].
/// Thelen (2003) eqs. 1-2 (after Winters 1995). The excitation is not clamped (OpenSim does not).
/// Domain: tau_act, tau_deact > 0 [s]; a_min in [0, 1). Range: any real [1/s].
// Thelen DG (2003) J Biomech Eng 125:70-77, eqs. 1-2.
double firstOrderActivationDerivative(double excitation, double activation, double tauActivation,
                                      double tauDeactivation, double minimumActivation);

/// De Groote et al. (2016) activation dynamics with a tanh switch between activation and
/// deactivation, as OpenSim's DeGrooteFregly2016Muscle:
///   f = 0.5 tanh(b (u - a)),
///   da/dt = [ (f + 0.5) / (tau_act (0.5 + 1.5 a)) + (0.5 - f) (0.5 + 1.5 a) / tau_deact ] (u - a)
/// with b = activation_dynamics_smoothing (0.1 in the paper and in OpenSim's default; large b
/// approaches the discontinuous first-order model). Activation is not clamped.
/// Domain: tau_act, tau_deact, b > 0. Range: any real [1/s].
// De Groote F et al. (2016) Ann Biomed Eng 44:2922-2936, eq. 2 and supplement.
double deGrooteActivationDerivative(double excitation, double activation, double tauActivation,
                                    double tauDeactivation, double smoothing);

}  // namespace neuromech
