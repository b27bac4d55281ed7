#pragma once
/// @file posture_task.hpp
/// Joint-posture task: a chosen subset of the generalized coordinates.
#include <vector>

#include "neuromech/control/task.hpp"

namespace neuromech {

/// Coordinates q[i] for i in `coordinates`: x = q[i] (radians or meters), xdot = u[i], J = the
/// rows of the identity, Jdot u = 0. Valid for coordinates whose speed is qdot (all but those of
/// Ball and Free joints, which the constructor rejects).
class PostureTask : public Task {
  public:
    /// Throws std::out_of_range for an index outside [0, nq), std::invalid_argument for a repeated
    /// index, an empty list, or a coordinate of a Ball or Free joint.
    PostureTask(const Model& model, std::vector<int> coordinates);
    void update(const Model& model, Data& data) override;
    /// The coordinate indices, in task order.
    const std::vector<int>& coordinates() const { return coords_; }

  private:
    std::vector<int> coords_;
};

}  // namespace neuromech
