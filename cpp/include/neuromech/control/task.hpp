#pragma once
/// @file task.hpp
/// The task interface of the task-space controllers: a task owns its preallocated buffers (task
/// coordinates x, velocity xdot = J u, Jacobian J, and the bias acceleration Jdot u, so that
/// xddot = J udot + Jdot u) and refreshes them from the state in a Data (TSID's task objects are
/// the model for this). Consumed by operational_space.hpp, prioritized_control.hpp and
/// support_consistent.hpp. update() allocates nothing.
#include <Eigen/Core>
#include <string>

#include "neuromech/multibody/data.hpp"
#include "neuromech/multibody/model.hpp"

namespace neuromech {

/// Base class of the tasks. Sizes: dim() = m task coordinates, nu generalized speeds.
class Task {
  public:
    virtual ~Task() = default;
    Task(const Task&) = default;
    Task& operator=(const Task&) = default;

    /// Refreshes x, xdot, J and Jdot u at the state in `data` (setState(q, u) must have been
    /// called; throws std::invalid_argument otherwise). Allocation-free.
    virtual void update(const Model& model, Data& data) = 0;

    /// Number of task coordinates m.
    int dim() const { return static_cast<int>(x_.size()); }
    /// Number of generalized speeds the Jacobian acts on.
    int nu() const { return static_cast<int>(J_.cols()); }
    /// A label for messages and Python ("com", a body name, ...).
    const std::string& name() const { return name_; }
    /// Task coordinates [m]: see each task for their units and frame.
    const Eigen::VectorXd& position() const { return x_; }
    /// Task velocity J u [m]: see each task.
    const Eigen::VectorXd& velocity() const { return xdot_; }
    /// Task Jacobian J [m x nu]: xdot = J u.
    const Eigen::MatrixXd& jacobian() const { return J_; }
    /// Bias acceleration Jdot u [m]: the task acceleration when udot = 0.
    const Eigen::VectorXd& jdotU() const { return jdotu_; }

  protected:
    /// Buffers of a task of `dim` coordinates on a model with `nu` speeds, zeroed.
    Task(std::string name, int dim, int nu);
    /// Throws unless the velocity stage of `data` is current (setState after the last
    /// setPosition).
    void requireVelocities(const Data& data) const;

    std::string name_;
    Eigen::VectorXd x_, xdot_, jdotu_;
    Eigen::MatrixXd J_;
};

}  // namespace neuromech
