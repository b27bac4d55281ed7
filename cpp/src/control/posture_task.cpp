#include "neuromech/control/posture_task.hpp"

#include <algorithm>

#include "neuromech/core/error.hpp"

namespace neuromech {

PostureTask::PostureTask(const Model& model, std::vector<int> coordinates)
    : Task("posture", static_cast<int>(coordinates.size()), model.nu()),
      coords_(std::move(coordinates)) {
    if (coords_.empty()) fail("PostureTask: no coordinates given");
    const RigidBodyTree& tree = model.tree();
    for (size_t r = 0; r < coords_.size(); ++r) {
        const int i = coords_[r];
        if (i < 0 || i >= model.nq())
            failIndex("PostureTask: coordinate index ", i, " out of range [0, ", model.nq(), ")");
        if (std::count(coords_.begin(), coords_.end(), i) > 1)
            fail("PostureTask: coordinate '", model.coordinateNames()[i], "' is listed twice");
        const JointModel jm = tree.joint(tree.dofBody(i)).type;
        if (jm == JointModel::Ball || jm == JointModel::Free)
            fail("PostureTask: coordinate '", model.coordinateNames()[i],
                 "' belongs to a Ball or Free joint, whose speeds are not coordinate rates");
        J_(static_cast<int>(r), i) = 1.0;
    }
}

void PostureTask::update(const Model& model, Data& data) {
    requireVelocities(data);
    for (size_t r = 0; r < coords_.size(); ++r) {
        x_[static_cast<int>(r)] = data.q[coords_[r]];
        xdot_[static_cast<int>(r)] = data.u[coords_[r]];
    }
}

}  // namespace neuromech
