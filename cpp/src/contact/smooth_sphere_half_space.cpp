#include "neuromech/contact/smooth_sphere_half_space.hpp"

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

void checkSmoothSphereHalfSpaceParameters(const SmoothSphereHalfSpaceParameters& p,
                                          const char* where) {
    const std::pair<const char*, double> values[] = {
        {"stiffness", p.stiffness},
        {"dissipation", p.dissipation},
        {"static_friction", p.staticFriction},
        {"dynamic_friction", p.dynamicFriction},
        {"viscous_friction", p.viscousFriction},
        {"derivative_smoothing", p.constantContactForce},
        {"hertz_smoothing", p.hertzSmoothing},
        {"hunt_crossley_smoothing", p.huntCrossleySmoothing}};
    for (const auto& [name, v] : values)
        if (!std::isfinite(v) || v < 0)
            fail(where, ": ", name, " must be finite and >= 0, got ", v);
    if (!(p.transitionVelocity > 0) || !std::isfinite(p.transitionVelocity))
        fail(where, ": transition_velocity must be > 0, got ", p.transitionVelocity);
}

// Simbody SmoothSphereHalfSpaceForceImpl::calcForce (Simbody 3.7+, OpenSim 4
// SmoothSphereHalfSpaceForce); smoothing after De Groote's group (Falisse et al. 2019).
PointContactForce calcSmoothSphereHalfSpaceForce(const SmoothSphereHalfSpaceParameters& p,
                                                 const SphereHalfSpaceGeometry& g) {
    PointContactForce out;
    const Eigen::Vector3d x = -g.normal;  // half-space frame x: points into the solid
    const double indentation = g.radius + x.dot(g.center - g.planePoint);
    out.depth = indentation;
    const Eigen::Vector3d point = g.center + g.radius * x - 0.5 * indentation * x;
    const Eigen::Vector3d v =
        g.sphereMotion.pointVelocity(point) - g.halfSpaceMotion.pointVelocity(point);
    const double vnormal = v.dot(x);
    const Eigen::Vector3d vtangent = v - vnormal * x;
    const double cf = p.constantContactForce;
    const double k = 0.5 * std::pow(p.stiffness, 2.0 / 3.0);
    const double fh_pos = 4.0 / 3.0 * k * std::sqrt(g.radius * k) *
                          std::pow(std::sqrt(indentation * indentation + cf), 1.5);
    const double fh_smooth = fh_pos * (0.5 + 0.5 * std::tanh(p.hertzSmoothing * indentation));
    const double c = p.dissipation;
    const double fhc_pos = fh_smooth * (1.0 + 1.5 * c * vnormal);
    const double fhc_smooth =
        fhc_pos * (0.5 + 0.5 * std::tanh(p.huntCrossleySmoothing * (vnormal + 2.0 / (3.0 * c))));
    Eigen::Vector3d F = fhc_smooth * x;
    const double vslip = std::sqrt(vtangent.squaredNorm() + cf);
    const double vrel = vslip / p.transitionVelocity;
    const double us = p.staticFriction, ud = p.dynamicFriction, uv = p.viscousFriction;
    const double ff =
        fhc_smooth * (std::min(vrel, 1.0) * (ud + 2 * (us - ud) / (1 + vrel * vrel)) + uv * vslip);
    F += ff * vtangent / vslip;
    out.point = point;
    out.force = -F;  // Simbody applies -force to the sphere
    out.normalForce = fhc_smooth;
    out.potentialEnergy = 0.4 * fh_smooth * indentation;  // Simbody's approximation
    out.active = true;
    return out;
}

}  // namespace neuromech
