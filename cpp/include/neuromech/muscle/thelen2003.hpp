#pragma once
/// @file thelen2003.hpp
/// The Thelen (2003) Hill-type muscle as OpenSim's Thelen2003Muscle implements it: Gaussian
/// active force-length, exponential passive force-length, Thelen's force-velocity relation with
/// OpenSim's linear extrapolation, exponential-linear tendon, constant-thickness pennation and
/// first-order activation dynamics. Curves are pure functions of normalized quantities.
// Thelen DG (2003) Adjustment of muscle mechanics model parameters to simulate dynamic
// contractions in older adults. J Biomech Eng 125:70-77.
#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/muscle/muscle_spec.hpp"

namespace neuromech {
namespace thelen2003 {

/// Active force-length f_L(l) = exp(-(l - 1)^2 / kShapeActive), l = normalized fiber length.
/// Domain: l real, kShapeActive > 0. Range: (0, 1], f_L(1) = 1. Thelen (2003) eq. 4 (OpenSim
/// uses kShapeActive where the paper writes gamma).
// Thelen (2003) eq. 4.
double activeForceLength(double normFiberLength, double kShapeActive);
/// d f_L / d l.
double activeForceLengthDerivative(double normFiberLength, double kShapeActive);

/// Passive force-length f_PE(l) = (exp(k (l - 1) / e0) - 1) / (exp(k) - 1) for l > 1, else 0,
/// k = kShapePassive, e0 = FmaxMuscleStrain. Domain: l real; k, e0 > 0. Range: [0, inf),
/// f_PE(1 + e0) = 1. Thelen (2003) eq. 3.
// Thelen (2003) eq. 3.
double passiveForceLength(double normFiberLength, double kShapePassive, double fMaxMuscleStrain);
/// d f_PE / d l.
double passiveForceLengthDerivative(double normFiberLength, double kShapePassive,
                                    double fMaxMuscleStrain);

/// Tendon force-length f_T(l_T) of tendon strain e = l_T - 1 (l_T normalized by slack length):
/// 0 for e <= 0; F_toe (exp(k_toe e / e_toe) - 1) / (exp(k_toe) - 1) for 0 < e <= e_toe;
/// k_lin (e - e_toe) + F_toe above, with k_toe = 3, F_toe = 0.33 and e_toe, k_lin chosen
/// (exactly, as OpenSim: e_toe = 99 e0 e^3 / (166 e^3 - 67), k_lin = 0.67 / (e0 - e_toe)) so the
/// curve is C1 and f_T(1 + e0) = 1, e0 = FmaxTendonStrain. Domain: l_T real. Range: [0, inf).
// Thelen (2003) eq. 5.
double tendonForceLength(double normTendonLength, double fMaxTendonStrain);
/// d f_T / d l_T.
double tendonForceLengthDerivative(double normTendonLength, double fMaxTendonStrain);

/// Thelen's force-velocity relation solved for velocity, as OpenSim's calcdlceN: the
/// normalized fiber velocity v (fiber lengths per second / v_max) at which the active fiber
/// force a f_L f_V equals `activeForce` = F_m (normalized):
///   v = (0.25 + 0.75 a)(F_m - a f_L) / b, b = a f_L + F_m / Af (shortening, F_m <= a f_L),
///   b = (2 + 2/Af)(a f_L Flen - F_m) / (Flen - 1) (lengthening),
/// for 0 < F_m < thr a f_L Flen (thr = fv_linear_extrap_threshold); outside, the relation is
/// extrapolated linearly from F_m = 0 and from F_m = thr a f_L Flen. Thelen (2003) eqs. 6-7.
/// Domain: a, f_L > 0; Af > 0; Flen > 1. Range: real (v = 0 at F_m = a f_L).
// Thelen (2003) eqs. 6-7; the linear extrapolation is OpenSim's.
double normFiberVelocity(double activation, double activeForceLength, double activeForce, double af,
                         double flen, double extrapThreshold);
/// d v / d F_m of normFiberVelocity (OpenSim's calcDdlceDaFalFv).
double normFiberVelocityDerivative(double activation, double activeForceLength, double activeForce,
                                   double af, double flen, double extrapThreshold);
/// The force-velocity multiplier f_V at normalized fiber velocity v: Newton's method on
/// normFiberVelocity from f_V = 1, stopping when |v(F) - v| < tolerance (OpenSim's calcfvInv:
/// the returned value is one Newton step past the last check, clamped at 0). Throws
/// std::runtime_error after maxIterations. Range: [0, inf), f_V(0) = 1.
double forceVelocityMultiplier(double activation, double activeForceLength,
                               double normFiberVelocity, double af, double flen,
                               double extrapThreshold, double tolerance, int maxIterations);
/// The same f_V in closed form: the exact root of normFiberVelocity(a, f_L, F) = v, which
/// forceVelocityMultiplier (OpenSim's calcfvInv) approaches by Newton's method. Each piece of
/// Thelen's relation is a linear fractional (eq. 6 with eq. 7's b linear in F) or linear
/// (OpenSim's extrapolation) function of F, so it inverts exactly; v(F) is continuous and
/// increasing, so v picks the piece: v <= -(0.25 + 0.75 a) (F <= 0, extrapolated),
///   F = a f_L (s + v) / (s - v / Af) for v <= 0 (shortening, s = 0.25 + 0.75 a),
///   F = a f_L (s + k Flen v) / (s + k v), k = (2 + 2/Af) / (Flen - 1) (lengthening),
/// and the extrapolation past F = thr a f_L Flen. Returns max(0, F / (a f_L)) as
/// forceVelocityMultiplier does; never throws. Domain as normFiberVelocity. Thelen (2003) eqs. 6-7.
// Thelen (2003) eqs. 6-7 inverted; the linear extrapolation is OpenSim's.
double forceVelocityMultiplierClosedForm(double activation, double activeForceLength,
                                         double normFiberVelocity, double af, double flen,
                                         double extrapThreshold);

}  // namespace thelen2003

/// A compiled Thelen2003Muscle. Compliant tendon: OpenSim's model, fiber length the state.
/// ignore_tendon_compliance = true (which OpenSim's Thelen2003Muscle rejects) gives a rigid
/// tendon of slack length: fiber length from the pennation geometry, fiber velocity
/// (v_MT cos alpha), f_V from Thelen's relation at that velocity, tendon force = fiber force
/// along the tendon. ignore_activation_dynamics = true (also rejected by OpenSim's class) makes
/// the activation the excitation (clamped to minimum_activation): no activation state.
class Thelen2003Muscle {
  public:
    /// Checks the parameters as OpenSim does (Thelen2003Muscle, pennation and activation
    /// models); throws std::invalid_argument naming the property.
    explicit Thelen2003Muscle(const MuscleSpec& spec);
    const MuscleSpec& spec() const { return spec_; }
    const FixedWidthPennation& pennation() const { return pennation_; }
    double minimumFiberLength() const { return pennation_.minFiberLength; }

    /// The state at fiber length `fiberLength` [m] (clamped at the minimum), as OpenSim's
    /// calcMuscleLengthInfo / calcFiberVelocityInfo / calcMuscleDynamicsInfo: the fiber
    /// velocity follows from the force balance (f_V = (f_T / cos alpha - f_PE) / (a f_L)).
    MuscleState state(double activation, double mtuLength, double mtuSpeed,
                      double fiberLength) const;
    /// OpenSim's computeInitialFiberEquilibrium (initMuscleState): Newton's method on the fiber
    /// length from l_T = 1.01 l_T^slack, tolerance 1e-8 F_max, at most 20 iterations, with the
    /// MTU speed shared between fiber and tendon by their stiffnesses.
    EquilibriumResult equilibrium(double activation, double mtuLength, double mtuSpeed) const;
    /// da/dt (firstOrderActivationDerivative with this muscle's constants).
    double activationDerivative(double excitation, double activation) const;

  private:
    MuscleSpec spec_;
    FixedWidthPennation pennation_;
    double fal(double l) const;
    double fpe(double l) const;
    double fse(double l) const;
    MuscleState rigidState(double activation, double mtuLength, double mtuSpeed) const;
};

}  // namespace neuromech
