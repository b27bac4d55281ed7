#include "neuromech/control/orientation_task.hpp"

#include <Eigen/Geometry>

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {
// Rotation vector (axis * angle) of a rotation matrix.
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& R) {
    const Eigen::AngleAxisd aa(R);
    return aa.axis() * aa.angle();
}
}  // namespace

OrientationTask::OrientationTask(const Model& model, int body)
    : Task(body >= 1 && body < model.numBodies() ? model.bodyNames()[body] : "", 3, model.nu()),
      body_(body) {
    if (body < 1 || body >= model.numBodies())
        failIndex("OrientationTask: body index ", body, " out of range [1, ", model.numBodies(),
                  ")");
}

void OrientationTask::update(const Model& model, Data& data) {
    requireVelocities(data);
    const RigidBodyTreeData& t = data.tree;
    R_ = t.R[body_];
    x_ = rotationVector(R_);
    // Angular parts of the spatial velocity and bias acceleration (ground Plücker coordinates:
    // the angular part is the body's angular velocity / acceleration whatever the reference point).
    xdot_ = t.v[body_].head<3>();
    jdotu_ = t.aBias[body_].head<3>();
    J_.setZero();
    const RigidBodyTree& tree = model.tree();
    for (int a = body_; a > 0; a = tree.joint(a).parent) {
        const TreeJoint& j = tree.joint(a);
        J_.middleCols(j.uStart, j.nu) = t.S.block(0, j.uStart, 3, j.nu);
    }
}

Eigen::Vector3d orientationError(const Eigen::Matrix3d& R_desired, const Eigen::Matrix3d& R) {
    return rotationVector(R_desired * R.transpose());
}

}  // namespace neuromech
