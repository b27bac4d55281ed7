#pragma once
/// @file data.hpp
/// The workspace made from a Model: the Simbody State and every buffer that kernels fill, so that
/// a control loop allocates nothing after construction.
#include <Simbody.h>

#include <Eigen/Core>

#include "neuromech/multibody/model.hpp"

namespace neuromech {

/// Buffers for one thread of computation on one Model. Sizes: nq, nu, nb = numBodies().
struct Data {
    explicit Data(const Model& model);

    SimTK::State state;           ///< Simbody state (q, u, caches)
    Eigen::VectorXd q, u;         ///< last pose and speeds set [nq], [nu]
    Eigen::MatrixXd M;            ///< mass matrix [nu x nu]
    Eigen::VectorXd bias;         ///< Coriolis/centrifugal/gyroscopic b(q,u) [nu]
    Eigen::VectorXd gravity;      ///< generalized gravity g(q) [nu] (M qdd + b + g = tau)
    Eigen::VectorXd tau;          ///< inverse dynamics result [nu]
    Eigen::VectorXd qdd;          ///< forward dynamics result [nu]
    Eigen::MatrixXd markers;      ///< marker positions in ground [nm x 3]
    Eigen::Vector3d com, comVelocity, comJdotU;  ///< system mass center [m], [m/s], [m/s^2]
    Eigen::MatrixXd comJacobian;  ///< d com / d u [3 x nu]

    // Simbody-side scratch (kept to avoid allocation in kernels).
    SimTK::Vector sbMobForces, sbUdot, sbResidual, sbTmp;
    SimTK::Vector_<SimTK::SpatialVec> sbBodyForces, sbGravityForces;
    SimTK::Matrix sbM;
    SimTK::Matrix_<SimTK::Vec3> sbJS;
    SimTK::Array_<SimTK::MobilizedBodyIndex> sbComBodies;
    SimTK::Array_<SimTK::Vec3> sbComStations;
    SimTK::Vector_<SimTK::Vec3> sbJSDotu;
};

}  // namespace neuromech
