#pragma once
/// @file sphere_half_space.hpp
/// The geometry shared by the sphere-on-half-space contact models: where a sphere and a
/// half-space are, how their bodies move, and the point force that a contact model returns.
/// Everything is in ground [m, m/s, N].
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace neuromech {

/// Rigid motion of a body at one instant, in ground: v(p) = velocity + angularVelocity x (p -
/// origin).
struct RigidMotion {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();           ///< a point of the body [m]
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();         ///< of that point [m/s]
    Eigen::Vector3d angularVelocity = Eigen::Vector3d::Zero();  ///< [rad/s]
    /// Velocity [m/s] of the body point currently at `p`.
    Eigen::Vector3d pointVelocity(const Eigen::Vector3d& p) const {
        return velocity + angularVelocity.cross(p - origin);
    }
};

/// A sphere and a half-space at one instant. The half-space is OpenSim's ContactHalfSpace:
/// the solid is x > 0 of its frame, so its outward normal is -x of that frame.
struct SphereHalfSpaceGeometry {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();      ///< sphere center [m]
    double radius = 0.0;                                   ///< [m]
    Eigen::Vector3d planePoint = Eigen::Vector3d::Zero();  ///< origin of the half-space frame [m]
    Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  ///< unit outward normal (into free space)
    RigidMotion sphereMotion;                           ///< motion of the sphere's body
    RigidMotion halfSpaceMotion;                        ///< motion of the half-space's body

    /// Penetration depth [m]: radius minus the center's height above the plane (> 0 in contact).
    double depth() const { return radius - normal.dot(center - planePoint); }
};

/// The force of one contact: `force` acts on the sphere's body at `point` (the half-space's body
/// receives its opposite at the same point).
struct PointContactForce {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< application point [m]
    Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< on the sphere [N]
    double depth = 0.0;                               ///< penetration [m] (may be < 0)
    double normalForce = 0.0;                         ///< component along the outward normal [N]
    double potentialEnergy = 0.0;                     ///< elastic energy stored [J]
    bool active = false;                              ///< whether a force is applied
};

}  // namespace neuromech
