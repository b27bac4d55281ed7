#pragma once
/// @file body_wrench_jacobian.hpp
/// J_b^T f for a spatial force on one body: its generalized forces, found by walking only the
/// joints between the body and ground (the backward pass of the recursive Newton-Euler
/// algorithm, Featherstone 2008 sec. 5.3, restricted to one body's ancestors: the generalized
/// force of joint k is S_k . f for every joint k on the chain, in ground Plücker coordinates).
/// O(depth of the body) instead of O(bodies): for forces on a few bodies at a time (a muscle
/// path's unit tension); multiplyBySystemJacobianTranspose (dynamics.hpp) for forces on many.
// Featherstone R (2008) Rigid Body Dynamics Algorithms. Springer, sec. 5.3.
#include <Eigen/Core>

#include "neuromech/multibody/data.hpp"
#include "neuromech/multibody/model.hpp"

namespace neuromech {

/// The spatial force [6] of a force [N] through a point, both in ground: (p x f, f), the
/// moment about the ground origin [N m] then the force (ground Plücker coordinates).
inline Vector6d calcPluckerForce(const Eigen::Vector3d& pointInGround,
                                 const Eigen::Vector3d& forceInGround) {
    Vector6d w;
    w.head<3>() = pointInGround.cross(forceInGround);
    w.tail<3>() = forceInGround;
    return w;
}

/// out [nu] += J_b^T w: the generalized forces of the spatial force w (ground Plücker
/// coordinates, calcPluckerForce) on body `body` (1..numBodies()-1; 0 = ground adds nothing), at
/// the pose in data (setPosition / setState done). Only the u of the joints between the body and
/// ground are touched. Allocation-free; the body index is the caller's invariant (asserted).
void addBodyWrenchGeneralizedForces(const Model& model, const Data& data, int body,
                                    const Vector6d& w, Eigen::Ref<Eigen::VectorXd> out);

}  // namespace neuromech
