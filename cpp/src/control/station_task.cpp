#include "neuromech/control/station_task.hpp"

#include "neuromech/core/error.hpp"

namespace neuromech {

StationTask::StationTask(const Model& model, int body, const Eigen::Vector3d& station)
    : Task(body >= 1 && body < model.numBodies() ? model.bodyNames()[body] : "", 3, model.nu()),
      body_(body),
      station_(station) {
    if (body < 1 || body >= model.numBodies())
        failIndex("StationTask: body index ", body, " out of range [1, ", model.numBodies(), ")");
    if (!station.allFinite()) fail("StationTask: the station on '", name_, "' is not finite");
}

void StationTask::update(const Model& model, Data& data) {
    requireVelocities(data);
    const RigidBodyTreeData& t = data.tree;
    x_ = t.p[body_] + t.R[body_] * station_;
    xdot_ = stationVelocity(t, body_, station_);
    jdotu_ = stationJdotU(t, body_, station_);
    stationJacobian(model.tree(), t, body_, station_, J_);
}

}  // namespace neuromech
