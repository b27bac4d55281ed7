#pragma once
/// @file dynamics.hpp
/// Equations of motion of the unconstrained tree: M(q) qdd + b(q,u) + g(q) = tau + J^T F_ext.
/// Generalized forces are in the units of the coordinates ([N m] rotational, [N] translational).
#include <Eigen/Core>

#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

/// External loads: one spatial force per body (index 0 = ground, ignored), expressed in ground,
/// as (torque [N m]; force [N]) acting at the body frame's origin. Shape [nb x 6].
using BodyForces = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

/// Fills data.M [nu x nu] at the pose in data.
void computeMassMatrix(const Model& model, Data& data);
/// Fills data.bias = b(q,u), Coriolis, centrifugal and gyroscopic forces (needs setState).
void computeBias(const Model& model, Data& data);
/// Fills data.gravity = g(q), the generalized force of gravity with the sign of M qdd + b + g.
void computeGravity(const Model& model, Data& data);
/// Fills data.tau = M qdd + b + g - J^T F_ext (needs setState). `external` may be empty.
void computeInverseDynamics(const Model& model, Data& data, VectorRef qdd,
                            const BodyForces* external = nullptr);
/// Fills data.qdd = M^-1 (tau - b - g + J^T F_ext) in O(n) (needs setState).
void computeForwardDynamics(const Model& model, Data& data, VectorRef tau,
                            const BodyForces* external = nullptr);
/// out = M^-1 v in O(n) at the pose in data.
void multiplyByMInv(const Model& model, Data& data, VectorRef v, Eigen::Ref<Eigen::VectorXd> out);
/// out = M v in O(n) at the pose in data.
void multiplyByM(const Model& model, Data& data, VectorRef v, Eigen::Ref<Eigen::VectorXd> out);
/// Converts a force [N] applied at a point on a body and a torque [N m], both in ground, into the
/// body's row of a BodyForces array (adds to it).
void addPointForce(const Model& model, const Data& data, BodyForces& forces, int body,
                   const Eigen::Vector3d& pointInBody, const Eigen::Vector3d& forceInGround,
                   const Eigen::Vector3d& torqueInGround = Eigen::Vector3d::Zero());

}  // namespace neuromech
