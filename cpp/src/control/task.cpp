#include "neuromech/control/task.hpp"

#include "neuromech/core/error.hpp"

namespace neuromech {

Task::Task(std::string name, int dim, int nu)
    : name_(std::move(name)),
      x_(Eigen::VectorXd::Zero(dim)),
      xdot_(Eigen::VectorXd::Zero(dim)),
      jdotu_(Eigen::VectorXd::Zero(dim)),
      J_(Eigen::MatrixXd::Zero(dim, nu)) {}

void Task::requireVelocities(const Data& data) const {
    if (!data.tree.velocityValid)
        fail("task '", name_,
             "' needs velocities: call setState(q, u) after the last setPosition(q)");
}

}  // namespace neuromech
