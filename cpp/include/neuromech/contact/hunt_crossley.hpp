#pragma once
/// @file hunt_crossley.hpp
/// Hunt-Crossley compliant contact of a sphere on a half-space with Stribeck friction, as
/// Simbody's HuntCrossleyForce (used by OpenSim's HuntCrossleyForce) computes it.
#include "neuromech/contact/sphere_half_space.hpp"

namespace neuromech {

/// Material of one contact surface (OpenSim HuntCrossleyForce::ContactParameters).
struct HuntCrossleyMaterial {
    double stiffness = 0.0;        ///< [N/m^2], >= 0 (Simbody uses stiffness^(2/3))
    double dissipation = 0.0;      ///< [s/m], >= 0
    double staticFriction = 0.0;   ///< coefficient, >= 0
    double dynamicFriction = 0.0;  ///< coefficient, >= 0
    double viscousFriction = 0.0;  ///< [s/m], >= 0
};

/// Parameters of one sphere-half-space pair.
struct HuntCrossleyParameters {
    HuntCrossleyMaterial sphere;       ///< the sphere's surface
    HuntCrossleyMaterial halfSpace;    ///< the half-space's surface
    double transitionVelocity = 0.01;  ///< Stribeck transition velocity [m/s], > 0
};

/// Throws std::invalid_argument naming `where` if a parameter is negative or not finite, or the
/// transition velocity is not positive.
void checkHuntCrossleyParameters(const HuntCrossleyParameters& p, const char* where);

/// The contact force of a sphere on a half-space (Hunt & Crossley 1975, J. Appl. Mech. 42:440;
/// Simbody HuntCrossleyForce with its friction model, Sherman et al. 2011). Hertz force
/// 4/3 k d sqrt(R k d) with the effective stiffness of the two surfaces in series, dissipation
/// (1 + 3/2 c v_n), friction f (min(v/vt,1)(ud + 2(us-ud)/(1+(v/vt)^2)) + uv v). No force when
/// the depth is <= 0 or the Hunt-Crossley force is <= 0 (`active` false).
PointContactForce calcHuntCrossleyForce(const HuntCrossleyParameters& p,
                                        const SphereHalfSpaceGeometry& g);

}  // namespace neuromech
