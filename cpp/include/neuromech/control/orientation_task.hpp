#pragma once
/// @file orientation_task.hpp
/// Orientation task of a body frame (e.g. the torso).
#include "neuromech/control/task.hpp"

namespace neuromech {

/// The orientation of a body frame B in ground. x = the rotation vector (axis times angle [rad],
/// in ground) of R_GB; xdot = the angular velocity of B in ground [rad/s] (not d x / dt);
/// J = the angular rows of the frame Jacobian [3 x nu]; Jdot u = the angular acceleration at
/// udot = 0 [rad/s^2]. Desired accelerations are angular accelerations in ground; use
/// orientationError() for the feedback term.
class OrientationTask : public Task {
  public:
    /// The frame of body `body` (Model index >= 1); throws std::out_of_range for a bad index.
    OrientationTask(const Model& model, int body);
    void update(const Model& model, Data& data) override;
    /// The body index.
    int body() const { return body_; }
    /// R_GB at the last update.
    const Eigen::Matrix3d& rotation() const { return R_; }

  private:
    int body_;
    Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
};

/// Rotation vector [rad, ground] of R_desired R^T: the axis times angle that takes the frame with
/// orientation R (in ground) to R_desired, for a PD term  Kp e - Kd w.
Eigen::Vector3d orientationError(const Eigen::Matrix3d& R_desired, const Eigen::Matrix3d& R);

}  // namespace neuromech
