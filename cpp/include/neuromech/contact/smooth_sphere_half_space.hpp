#pragma once
/// @file smooth_sphere_half_space.hpp
/// Smoothed (twice differentiable) Hunt-Crossley contact of a sphere on a half-space, as
/// OpenSim 4's SmoothSphereHalfSpaceForce (Simbody SmoothSphereHalfSpaceForce) computes it.
#include "neuromech/contact/sphere_half_space.hpp"

namespace neuromech {

/// Parameters of OpenSim's SmoothSphereHalfSpaceForce (its defaults).
struct SmoothSphereHalfSpaceParameters {
    double stiffness = 1.0;            ///< plane-strain modulus [N/m^2], >= 0
    double dissipation = 0.0;          ///< [s/m], >= 0
    double staticFriction = 0.0;       ///< coefficient, >= 0
    double dynamicFriction = 0.0;      ///< coefficient, >= 0
    double viscousFriction = 0.0;      ///< [s/m], >= 0
    double transitionVelocity = 0.01;  ///< [m/s], > 0
    double constantContactForce =
        1e-5;                       ///< cf: keeps derivatives non-zero (<derivative_smoothing>)
    double hertzSmoothing = 300.0;  ///< bd [1/m]
    double huntCrossleySmoothing = 50.0;  ///< bv [s/m]
};

/// Throws std::invalid_argument naming `where` on negative or non-finite parameters.
void checkSmoothSphereHalfSpaceParameters(const SmoothSphereHalfSpaceParameters& p,
                                          const char* where);

/// The smoothed contact force (Serrurier et al., Simbody 3.7 SmoothSphereHalfSpaceForce;
/// De Groote/Falisse 2019 predictive simulations): Hertz force with sqrt(d^2 + cf) and
/// tanh(bd d) smoothing, Hunt-Crossley factor with tanh(bv (v_n + 2/(3c))), friction with
/// v = sqrt(|v_t|^2 + cf). Always `active` (a small force acts even out of contact).
PointContactForce calcSmoothSphereHalfSpaceForce(const SmoothSphereHalfSpaceParameters& p,
                                                 const SphereHalfSpaceGeometry& g);

}  // namespace neuromech
