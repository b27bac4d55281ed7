#include "neuromech/control/joint_pd_controller.hpp"

#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

JointPDController::JointPDController(Eigen::VectorXd qRef, Eigen::VectorXd kp, Eigen::VectorXd kd,
                                     std::string name)
    : qRef_(std::move(qRef)), kp_(std::move(kp)), kd_(std::move(kd)), name_(std::move(name)) {
    if (kp_.size() != kd_.size())
        fail("JointPDController: kp has size ", kp_.size(), ", kd ", kd_.size());
    for (int i = 0; i < kp_.size(); ++i)
        if (!(kp_[i] >= 0) || !(kd_[i] >= 0) || !std::isfinite(kp_[i]) || !std::isfinite(kd_[i]))
            fail("JointPDController: gains must be finite and >= 0; entry ", i,
                 " has kp = ", kp_[i], ", kd = ", kd_[i]);
}

void JointPDController::initialize(const Model& model) {
    checkSize("JointPDController qRef", qRef_.size(), model.nq());
    checkSize("JointPDController kp", kp_.size(), model.nu());
    checkSize("JointPDController kd", kd_.size(), model.nu());
}

void JointPDController::compute(const ControllerInput& in, ControllerOutput& out) {
    out.tau.array() = kp_.array() * (qRef_ - *in.q).array() - kd_.array() * in.u->array();
}

}  // namespace neuromech
