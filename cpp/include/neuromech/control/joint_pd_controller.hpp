#pragma once
/// @file joint_pd_controller.hpp
/// Joint-space proportional-derivative posture control: tau_i = kp_i (q_ref,i - q_i) - kd_i u_i
/// per coordinate (zero gains leave a coordinate unactuated, e.g. the pelvis).
#include <string>

#include "neuromech/control/controller.hpp"

namespace neuromech {

/// A torque-driven PD posture controller with per-coordinate gains.
class JointPDController : public Controller {
  public:
    /// qRef [nq] target posture; kp [nu] [N m/rad or N/m], kd [nu] [N m s/rad or N s/m], >= 0.
    /// Sizes are checked against the model at initialize().
    JointPDController(Eigen::VectorXd qRef, Eigen::VectorXd kp, Eigen::VectorXd kd,
                      std::string name = "joint_pd");
    std::string name() const override { return name_; }
    void initialize(const Model& model) override;
    void compute(const ControllerInput& in, ControllerOutput& out) override;
    const Eigen::VectorXd& qRef() const { return qRef_; }
    const Eigen::VectorXd& kp() const { return kp_; }
    const Eigen::VectorXd& kd() const { return kd_; }

  private:
    Eigen::VectorXd qRef_, kp_, kd_;
    std::string name_;
};

}  // namespace neuromech
