#pragma once
/// @file allocated_controller.hpp
/// A torque controller followed by an allocation stage: the inner controller's generalized
/// forces are the desired torques of a TorqueAllocation (e.g. static optimization to muscle
/// activations, optim/static_optimization_allocation.hpp), whose output is the controller's
/// output: muscle excitations for a muscle-driven simulation (sim/muscle_driven_closed_loop.hpp),
/// the muscles' torques for a torque-driven one. Allocation-free per tick.
#include <memory>
#include <string>
#include <vector>

#include "neuromech/control/balance_controller.hpp"
#include "neuromech/control/controller.hpp"

namespace neuromech {

/// inner controller -> desired torques -> allocation -> torques and excitations.
class AllocatedController : public Controller {
  public:
    /// Throws std::invalid_argument if either is null.
    AllocatedController(std::shared_ptr<Controller> inner,
                        std::shared_ptr<TorqueAllocation> allocation);
    /// "<inner name>+allocation".
    std::string name() const override;
    void initialize(const Model& model) override;
    void compute(const ControllerInput& in, ControllerOutput& out) override;
    /// The inner controller's signals.
    std::vector<std::string> signalNames() const override { return inner_->signalNames(); }
    void signals(Eigen::Ref<Eigen::VectorXd> out) const override { inner_->signals(out); }
    /// The inner controller's torques at the last tick [nu].
    const Eigen::VectorXd& desiredTorque() const { return inner_out_.tau; }

  private:
    std::shared_ptr<Controller> inner_;
    std::shared_ptr<TorqueAllocation> allocation_;
    ControllerOutput inner_out_;
};

}  // namespace neuromech
