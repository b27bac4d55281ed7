#pragma once
/// @file data.hpp
/// The workspace made from a Model: the kinematics of neuromech's rigid-body tree and every buffer
/// that kernels fill, so that a control loop allocates nothing after construction.
#include <Simbody.h>

#include <Eigen/Core>

#include "neuromech/multibody/model.hpp"
#include "neuromech/multibody/rigid_body_tree.hpp"

namespace neuromech {

/// The Simbody State of a Data, kept in step with the Data's q and u on demand. setPosition and
/// setState only record q (and u); the first read of the state afterwards copies them in and
/// realizes it (to Position, or to Velocity after setState). neuromech's kernels never read it:
/// it serves code that still calls Simbody directly with `data.state` (it converts implicitly to
/// `const SimTK::State&`), and the tests, which use Simbody as the reference.
class SimbodyState {
  public:
    /// No model yet (Data assigns the real one).
    SimbodyState() = default;
    /// Starts at `model`'s default state with the given q [nq] and u [nu].
    SimbodyState(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& u);
    /// The state at the last q (and u) set, realized to Position (Velocity after setState).
    const SimTK::State& get() const {
        if (dirty_) sync();
        return state_;
    }
    /// Same as get(), so that `data.state` can be passed where Simbody takes a const State&.
    operator const SimTK::State&() const { return get(); }
    /// Records q (and u when `u` is non-null) to be copied in at the next read.
    void set(const Eigen::VectorXd& q, const Eigen::VectorXd* u);

  private:
    void sync() const;
    const Model* model_ = nullptr;
    mutable SimTK::State state_;
    Eigen::VectorXd q_, u_;
    mutable bool dirty_ = false;
    bool velocity_ = true;
};

/// Buffers for one thread of computation on one Model. Sizes: nq, nu, nb = numBodies(),
/// nm = numMarkers().
struct Data {
    /// Buffers sized for `model`, at its default q and u (kinematics computed).
    explicit Data(const Model& model);

    SimbodyState state;       ///< Simbody state, synchronized on demand (see SimbodyState)
    Eigen::VectorXd q, u;     ///< last pose and speeds set [nq], [nu]
    Eigen::MatrixXd M;        ///< mass matrix [nu x nu]
    Eigen::VectorXd bias;     ///< Coriolis/centrifugal/gyroscopic b(q,u) [nu]
    Eigen::VectorXd gravity;  ///< generalized gravity g(q) [nu] (M qdd + b + g = tau + F_c)
    Eigen::VectorXd tau;      ///< inverse dynamics result [nu] (dynamics.hpp; with F_c)
    Eigen::VectorXd qdd;      ///< forward dynamics result [nu] (with F_c)
    Eigen::MatrixXd markers;  ///< marker positions in ground [nm x 3]
    Eigen::Vector3d com, comVelocity, comJdotU;  ///< system mass center [m], [m/s], [m/s^2]
    Eigen::MatrixXd comJacobian;                 ///< d com / d u [3 x nu]

    /// Kinematics and scratch of the rigid-body-tree kernels (filled by setPosition/setState).
    RigidBodyTreeData tree;
    /// Scratch for callers of multiplyBySystemJacobianTranspose (dynamics.hpp): [nb x 6], [nu].
    BodyForces bodyForces;
    Eigen::VectorXd generalizedForces;
    Eigen::VectorXd scratch;  ///< [nu], used by the dynamics kernels

    /// Simbody-side scratch, for code that still calls Simbody directly.
    SimTK::Vector sbTmp;
    SimTK::Vector_<SimTK::SpatialVec> sbBodyForces;
};

}  // namespace neuromech
