#include "neuromech/contact/hunt_crossley.hpp"

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {
void checkMaterial(const HuntCrossleyMaterial& m, const char* where, const char* surface) {
    const std::pair<const char*, double> values[] = {{"stiffness", m.stiffness},
                                                     {"dissipation", m.dissipation},
                                                     {"static_friction", m.staticFriction},
                                                     {"dynamic_friction", m.dynamicFriction},
                                                     {"viscous_friction", m.viscousFriction}};
    for (const auto& [name, v] : values)
        if (!std::isfinite(v) || v < 0)
            fail(where, ": ", surface, " ", name, " must be finite and >= 0, got ", v);
}
// Simbody combines the friction coefficients of the two surfaces by their harmonic mean.
double combine(double a, double b) { return (a != 0 || b != 0) ? 2 * a * b / (a + b) : 0.0; }
}  // namespace

void checkHuntCrossleyParameters(const HuntCrossleyParameters& p, const char* where) {
    checkMaterial(p.sphere, where, "sphere");
    checkMaterial(p.halfSpace, where, "half-space");
    if (!(p.transitionVelocity > 0) || !std::isfinite(p.transitionVelocity))
        fail(where, ": transition_velocity must be > 0, got ", p.transitionVelocity);
}

// Hunt & Crossley 1975; Simbody HuntCrossleyForceImpl::calcForce with the HalfSpace-Sphere
// collision of its GeneralContactSubsystem (surface 1 = half-space, surface 2 = sphere).
PointContactForce calcHuntCrossleyForce(const HuntCrossleyParameters& p,
                                        const SphereHalfSpaceGeometry& g) {
    PointContactForce out;
    const Eigen::Vector3d& n = g.normal;
    const double height = n.dot(g.center - g.planePoint);
    const double depth = g.radius - height;
    out.depth = depth;
    if (!(depth > 0)) return out;
    // Simbody stores stiffness^(2/3) per surface; the two act in series.
    const double k1 = std::pow(p.halfSpace.stiffness, 2.0 / 3.0);
    const double k2 = std::pow(p.sphere.stiffness, 2.0 / 3.0);
    if (!(k1 + k2 > 0)) return out;
    const double s1 = k2 / (k1 + k2), s2 = 1 - s1;
    // Midway between the surfaces, shifted toward the softer one.
    const Eigen::Vector3d point = g.center - n * (height + 0.5 * depth) + (depth * (0.5 - s1)) * n;
    const double k = k1 * s1;
    const double c = p.halfSpace.dissipation * s1 + p.sphere.dissipation * s2;
    const double fH = 4.0 / 3.0 * k * depth * std::sqrt(g.radius * k * depth);
    const Eigen::Vector3d v =
        g.halfSpaceMotion.pointVelocity(point) - g.sphereMotion.pointVelocity(point);
    const double vn = v.dot(n);
    const Eigen::Vector3d vt = v - vn * n;
    const double f = fH * (1 + 1.5 * c * vn);
    if (f <= 0) return out;
    Eigen::Vector3d force = f * n;
    const double vslip = vt.norm();
    if (vslip != 0) {
        const double us = combine(p.halfSpace.staticFriction, p.sphere.staticFriction);
        const double ud = combine(p.halfSpace.dynamicFriction, p.sphere.dynamicFriction);
        const double uv = combine(p.halfSpace.viscousFriction, p.sphere.viscousFriction);
        const double vrel = vslip / p.transitionVelocity;
        const double ff =
            f * (std::min(vrel, 1.0) * (ud + 2 * (us - ud) / (1 + vrel * vrel)) + uv * vslip);
        force += ff * vt / vslip;
    }
    out.point = point;
    out.force = force;
    out.normalForce = f;
    out.potentialEnergy = 0.4 * fH * depth;
    out.active = true;
    return out;
}

}  // namespace neuromech
