#pragma once
/// @file dynamics.hpp
/// Equations of motion of the unconstrained tree:
/// M(q) qdd + b(q,u) + g(q) = tau + J^T F_ext + F_c(q,u), with F_c the model's passive coordinate
/// forces (Model::coordinateForces(): OpenSim CoordinateLimitForce and SpringGeneralizedForce;
/// zero for most models). Inverse and forward dynamics include F_c, as OpenSim's do; b and g
/// alone (computeBias, computeGravity) do not.
/// Generalized forces are in the units of the coordinates ([N m] rotational, [N] translational).
#include <Eigen/Core>

#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

// BodyForces (rigid_body_tree.hpp): one spatial force per body (index 0 = ground, ignored),
// expressed in ground, as (torque [N m]; force [N]) acting at the body frame's origin; [nb x 6].
// The kernels below run on the Model's RigidBodyTree: RNEA for b, g and tau, CRBA for M, its
// sparse L^T D L factorization for M^-1 (Featherstone 2008, ch. 5 and 6).

/// Fills data.M [nu x nu] at the pose in data (composite-rigid-body algorithm).
void computeMassMatrix(const Model& model, Data& data);
/// Fills data.bias = b(q,u), Coriolis, centrifugal and gyroscopic forces (needs setState).
void computeBias(const Model& model, Data& data);
/// Fills data.gravity = g(q), the generalized force of gravity with the sign of M qdd + b + g.
void computeGravity(const Model& model, Data& data);
/// Fills data.tau = M qdd + b + g - J^T F_ext - F_c (needs setState). `external` may be empty.
void computeInverseDynamics(const Model& model, Data& data, VectorRef qdd,
                            const BodyForces* external = nullptr);
/// Fills data.qdd = M^-1 (tau - b - g + J^T F_ext + F_c) (needs setState): one RNEA, then M by the
/// CRBA and its sparse L^T D L factors, kept in data for later M^-1 products at the same pose.
void computeForwardDynamics(const Model& model, Data& data, VectorRef tau,
                            const BodyForces* external = nullptr);
/// out = M^-1 v at the pose in data, with the L^T D L factors of M (computed once per pose).
void multiplyByMInv(const Model& model, Data& data, VectorRef v, Eigen::Ref<Eigen::VectorXd> out);
/// out = M v in O(n) at the pose in data (RNEA at zero velocity and gravity).
void multiplyByM(const Model& model, Data& data, VectorRef v, Eigen::Ref<Eigen::VectorXd> out);
/// out [nu] = J^T F: the generalized forces of body spatial forces F [nb x 6] (rows: torque
/// [N m]; force [N], in ground, at each body origin; row 0 ignored), at the pose in data. The
/// equivalent of Simbody's multiplyBySystemJacobianTranspose; allocation-free.
void multiplyBySystemJacobianTranspose(const Model& model, Data& data, const BodyForces& forces,
                                       Eigen::Ref<Eigen::VectorXd> out);
/// Converts a force [N] applied at a point on a body and a torque [N m], both in ground, into the
/// body's row of a BodyForces array (adds to it).
void addPointForce(const Model& model, const Data& data, BodyForces& forces, int body,
                   const Eigen::Vector3d& pointInBody, const Eigen::Vector3d& forceInGround,
                   const Eigen::Vector3d& torqueInGround = Eigen::Vector3d::Zero());

}  // namespace neuromech
