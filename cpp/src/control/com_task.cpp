#include "neuromech/control/com_task.hpp"

#include "neuromech/core/error.hpp"

namespace neuromech {

ComTask::ComTask(const Model& model) : Task("com", 3, model.nu()) {
    if (!(model.totalMass() > 0)) fail("ComTask: the model has zero total mass");
}

void ComTask::update(const Model& model, Data& data) {
    requireVelocities(data);
    Eigen::Vector3d c, v, a;
    centerOfMass(model.tree(), data.tree, c, &J_, &v, &a);
    x_ = c;
    xdot_ = v;
    jdotu_ = a;
}

}  // namespace neuromech
