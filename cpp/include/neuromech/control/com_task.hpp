#pragma once
/// @file com_task.hpp
/// Whole-body center-of-mass position task.
#include "neuromech/control/task.hpp"

namespace neuromech {

/// The system mass center: x = c [m] in ground, xdot = its velocity [m/s], J = d c / d u
/// [3 x nu], Jdot u [m/s^2] (the kernels of rigid_body_tree.hpp, via centerOfMass).
class ComTask : public Task {
  public:
    /// A CoM task on `model`; throws std::invalid_argument if the model has no mass.
    explicit ComTask(const Model& model);
    void update(const Model& model, Data& data) override;
};

}  // namespace neuromech
