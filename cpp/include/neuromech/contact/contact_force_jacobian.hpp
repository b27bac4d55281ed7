#pragma once
/// @file contact_force_jacobian.hpp
/// The generalized contact forces' derivatives with respect to the coordinates and speeds,
/// dQ/dq and dQ/du [nu x nu], Q = sum_i J_i^T F_i, for linearly implicit integration
/// (rosenbrock2.hpp): the stiff part of a model standing on compliant contacts is the normal
/// stiffness and, far more, the regularized friction (mu N / v_transition).
#include <Eigen/Core>

#include "neuromech/contact/contact_set.hpp"

namespace neuromech {

/// Workspace of computeContactForceJacobian (station Jacobians [3 x nu]).
struct ContactForceJacobianData {
    explicit ContactForceJacobianData(const Model& model);
    Eigen::MatrixXd pointJacobian, centerJacobian, other;  ///< [3 x nu]
    Eigen::MatrixXd forceByPosition, forceByVelocity;      ///< [3 x nu]
};

/// Fills dQdq and dQdu [nu x nu] with the derivatives of the contact forces' generalized force
/// Q at the state in `data` (after setState) and time t [s]: per active contact, J_p^T (dF/dx)
/// J_c and J_p^T (dF/dv) J_p, with J_p and J_c the Jacobians of the sphere body's points at the
/// contact point and the sphere center relative to the half-space's body, and dF/dx, dF/dv
/// [3 x 3] the derivatives of the contact force with respect to a translation [m] and a
/// velocity [m/s] of the sphere's body, by central differences of the contact model. The terms
/// from the change of J with q are left out (an approximate Jacobian: W-methods stay second
/// order with it). `dQdt` [nu], when non-null, receives dQ/dt at fixed (q, u): the support
/// surface's motion, -J_p^T (dF/dx v_s + dF/dv a_s) for the contacts on it. Allocation-free.
void computeContactForceJacobian(const Model& model, Data& data, const ContactSet& contact,
                                 double t, ContactForceJacobianData& work,
                                 Eigen::Ref<Eigen::MatrixXd> dQdq, Eigen::Ref<Eigen::MatrixXd> dQdu,
                                 Eigen::VectorXd* dQdt = nullptr);

}  // namespace neuromech
