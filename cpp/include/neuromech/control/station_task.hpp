#pragma once
/// @file station_task.hpp
/// Position task of a point fixed on a body (a "station", e.g. the calcaneus mass center).
#include "neuromech/control/task.hpp"

namespace neuromech {

/// A body-fixed point: x = its position in ground [m], xdot = its velocity [m/s], J = station
/// Jacobian [3 x nu], Jdot u = its acceleration at udot = 0 [m/s^2].
class StationTask : public Task {
  public:
    /// The point at `station` (in the body frame [m]) on body `body` (Model index >= 1); throws
    /// std::out_of_range for a bad index.
    StationTask(const Model& model, int body, const Eigen::Vector3d& station);
    void update(const Model& model, Data& data) override;
    /// The body index.
    int body() const { return body_; }
    /// The point in the body frame [m].
    const Eigen::Vector3d& station() const { return station_; }

  private:
    int body_;
    Eigen::Vector3d station_;
};

}  // namespace neuromech
