#pragma once
/// @file angular_momentum_task.hpp
/// Task on the whole-body (centroidal) angular momentum: the angular rows of the centroidal
/// momentum matrix (Orin, Goswami & Lee 2013, "Centroidal dynamics of a humanoid robot", Auton.
/// Robots 35), as used by momentum-based balance control (Lee & Goswami 2012, "A momentum-based
/// balance controller for humanoid robots on non-level and non-stationary ground", Auton. Robots
/// 33): with the centre-of-mass acceleration fixed by a CoM task, the rate of the angular momentum
/// about the CoM decides where the centre of pressure falls.
#include <vector>

#include "neuromech/control/task.hpp"
#include "neuromech/multibody/rigid_body_tree.hpp"

namespace neuromech {

/// The angular momentum L of the whole model about its mass centre c, in ground [kg m^2/s]:
/// L = sum_i (I_i w_i + m_i (c_i - c) x v_i). xdot = L = J u with J [3 x nu] the angular rows
/// of the centroidal momentum matrix; Jdot u = dL/dt at udot = 0 [N m]; x = L too (there is no
/// position: the task is controlled through its rate, e.g. dL/dt = -k L). Desired accelerations
/// are rates dL/dt [N m].
class AngularMomentumTask : public Task {
  public:
    /// Throws std::invalid_argument for a model of zero total mass.
    explicit AngularMomentumTask(const Model& model);
    void update(const Model& model, Data& data) override;
    /// The linear momentum P = M cdot [kg m/s] and the mass centre c [m] of the last update.
    const Eigen::Vector3d& linearMomentum() const { return P_; }
    const Eigen::Vector3d& centerOfMass() const { return c_; }

  private:
    std::vector<SpatialInertia> composite_;
    Eigen::MatrixXd A_;  // spatial momentum matrix about the ground origin [6 x nu]
    Eigen::Vector3d P_ = Eigen::Vector3d::Zero(), c_ = Eigen::Vector3d::Zero();
};

}  // namespace neuromech
