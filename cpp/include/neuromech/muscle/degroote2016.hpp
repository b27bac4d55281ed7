#pragma once
/// @file degroote2016.hpp
/// The De Groote et al. (2016) muscle as OpenSim's DeGrooteFregly2016Muscle implements it:
/// analytic curves (active force-length as a sum of three Gaussian-like terms, exponential
/// passive and tendon curves, force-velocity through asinh), optional fiber damping, rigid or
/// compliant tendon with the normalized tendon force as the state, and tanh-smoothed activation
/// dynamics. OpenSim's versions of the published constants are used (the active force-length
/// passes through (1, 1), the force-velocity through (-1, 0) and (0, 1)).
// De Groote F, Kinney AL, Rao AV, Fregly BJ (2016) Evaluation of direct collocation optimal
// control problem formulations for solving the muscle redundancy problem. Ann Biomed Eng
// 44:2922-2936 (supplementary material for the curves).
#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/muscle/muscle_spec.hpp"

namespace neuromech {
namespace degroote2016 {

/// Normalized fiber lengths the curves are meant for (OpenSim's bounds).
constexpr double kMinNormFiberLength = 0.2, kMaxNormFiberLength = 1.8;
/// Normalized tendon force range searched by the equilibrium.
constexpr double kMinNormTendonForce = 0.0, kMaxNormTendonForce = 5.0;

/// Active force-length f_L(l) = sum_{i=1..3} b1i exp(-0.5 (x - b2i)^2 / (b3i + b4i x)^2),
/// x = (l - 1) / widthScale + 1. Domain: l in [0.2, 1.8] (defined for all l). Range: [0, 1],
/// f_L(1) = 1 (to 1e-12 with OpenSim's constants).
// De Groote et al. (2016) supplement, eq. S1.
double activeForceLength(double normFiberLength, double widthScale = 1.0);
/// d f_L / d l.
double activeForceLengthDerivative(double normFiberLength, double widthScale = 1.0);

/// Passive force-length f_PE(l) = (exp(kPE (l - 1) / e0) - exp(kPE (0.2 - 1) / e0)) /
/// (exp(kPE) - exp(kPE (0.2 - 1) / e0)), kPE = 4, e0 = passive strain at one norm force.
/// Domain: l real (meant for [0.2, 1.8]). Range: (-9e-5, inf) for e0 = 0.6 (negative only
/// below l = 0.2), f_PE(0.2) = 0, f_PE(1 + e0) = 1. Dimensionless.
// De Groote et al. (2016) supplement, eq. S2 (offset so that f_PE(0.2) = 0, as OpenSim).
double passiveForceLength(double normFiberLength, double strainAtOneNormForce = 0.6);
/// d f_PE / d l.
double passiveForceLengthDerivative(double normFiberLength, double strainAtOneNormForce = 0.6);

/// Force-velocity f_V(v) = d1 ln(d2 v + d3 + sqrt((d2 v + d3)^2 + 1)) + d4 = d1 asinh(d2 v + d3)
/// + d4. Domain: v in [-1, 1] (defined for all v). Range: [0, 1.794] on the domain,
/// f_V(-1) = 0, f_V(0) = 1.
// De Groote et al. (2016) supplement, eq. S4.
double forceVelocity(double normFiberVelocity);
/// d f_V / d v.
double forceVelocityDerivative(double normFiberVelocity);
/// v(f_V) = (sinh((f_V - d4) / d1) - d3) / d2.
double forceVelocityInverse(double forceVelocityMultiplier);

/// The tendon stiffness kT such that f_T(1 + e0) = 1: ln((1 + c3) / c1) / (1 + e0 - c2).
double tendonStiffness(double strainAtOneNormForce = 0.049);
/// Tendon force-length f_T(l_T) = c1 exp(kT (l_T - c2)) - c3, c1 = 0.2, c2 = 1, c3 = 0.2.
/// Domain: l_T real. Range: (-0.2, inf), f_T(1) = 0, f_T(1 + e0) = 1.
// De Groote et al. (2016) supplement, eq. S3 (kT from the strain, as OpenSim).
double tendonForceLength(double normTendonLength, double strainAtOneNormForce = 0.049);
/// d f_T / d l_T.
double tendonForceLengthDerivative(double normTendonLength, double strainAtOneNormForce = 0.049);
/// l_T(f_T) = ln((f_T + c3) / c1) / kT + c2.
double tendonForceLengthInverse(double normTendonForce, double strainAtOneNormForce = 0.049);

}  // namespace degroote2016

/// A compiled DeGrooteFregly2016Muscle. Compliant tendon: the state is the normalized tendon
/// force f_T; fiber length follows from l_T(f_T) and the constant fiber width
/// w = l_M^opt sin(alpha_opt): l_M = sqrt((l_MT - l_T)^2 + w^2). Rigid tendon: l_T = slack
/// length and tendon force = fiber force along the tendon (may be negative).
class DeGroote2016Muscle {
  public:
    /// Checks the parameters as OpenSim does; throws std::invalid_argument naming the property.
    explicit DeGroote2016Muscle(const MuscleSpec& spec);
    const MuscleSpec& spec() const { return spec_; }
    double fiberWidth() const { return width_; }

    /// The state at normalized tendon force `normTendonForce` (ignored for a rigid tendon), as
    /// OpenSim's calc*InfoHelper functions. Compliant tendon, explicit mode (the default):
    /// f_V = (f_T / cos alpha - f_PE) / (a f_L) and v = f_V^-1(f_V) (damping is not part of
    /// this balance in OpenSim's explicit mode); implicit mode: zero tendon velocity.
    MuscleState state(double activation, double mtuLength, double mtuSpeed,
                      double normTendonForce) const;
    /// OpenSim's computeInitialFiberEquilibrium: bisection on f_T in [0, 5] to an interval of
    /// 1e-10 of the residual f_T - F_M cos(alpha) / F_max with zero tendon velocity (100
    /// iterations at most). Fails when the residual has the same sign at both ends.
    EquilibriumResult equilibrium(double activation, double mtuLength, double mtuSpeed) const;
    /// The equilibrium residual f_T - F_M cos(alpha) / F_max at normalized tendon force f_T
    /// with zero tendon force rate (OpenSim's calcEquilibriumResidual).
    double equilibriumResidual(double activation, double mtuLength, double mtuSpeed,
                               double normTendonForce) const;
    /// da/dt (deGrooteActivationDerivative), 0 when activation dynamics is ignored.
    double activationDerivative(double excitation, double activation) const;

  private:
    MuscleSpec spec_;
    double width_ = 0;
    bool explicit_ = true;
    MuscleState evaluate(double a, double lMT, double vMT, bool rigid, bool explicitMode,
                         double normTendonForce) const;
};

}  // namespace neuromech
