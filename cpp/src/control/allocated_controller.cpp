#include "neuromech/control/allocated_controller.hpp"

#include "neuromech/core/error.hpp"

namespace neuromech {

AllocatedController::AllocatedController(std::shared_ptr<Controller> inner,
                                         std::shared_ptr<TorqueAllocation> allocation)
    : inner_(std::move(inner)), allocation_(std::move(allocation)) {
    if (!inner_) fail("AllocatedController: no inner controller");
    if (!allocation_) fail("AllocatedController: no allocation");
}

std::string AllocatedController::name() const { return inner_->name() + "+allocation"; }

void AllocatedController::initialize(const Model& model) {
    inner_->initialize(model);
    allocation_->initialize(model);
    inner_out_.tau = Eigen::VectorXd::Zero(model.nu());
    inner_out_.excitations.resize(0);
}

void AllocatedController::compute(const ControllerInput& in, ControllerOutput& out) {
    inner_out_.tau.setZero();
    inner_->compute(in, inner_out_);
    allocation_->allocate(in, inner_out_.tau, out);
}

}  // namespace neuromech
