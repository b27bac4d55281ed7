#include "neuromech/control/angular_momentum_task.hpp"

#include "neuromech/core/error.hpp"

namespace neuromech {

AngularMomentumTask::AngularMomentumTask(const Model& model)
    : Task("angular_momentum", 3, model.nu()),
      composite_(model.numBodies()),
      A_(Eigen::MatrixXd::Zero(6, model.nu())) {
    if (!(model.totalMass() > 0)) fail("AngularMomentumTask: the model has zero total mass");
}

void AngularMomentumTask::update(const Model& model, Data& data) {
    requireVelocities(data);
    const RigidBodyTree& tree = model.tree();
    RigidBodyTreeData& d = data.tree;
    updateBodyInertias(tree, d);
    // Spatial momentum matrix about the ground origin from composite inertias (in ground
    // coordinates they add without transforms): column k of joint b is Ic_b S_k.
    const std::vector<int>& order = tree.order();
    Vector6d hdot = Vector6d::Zero();
    for (int b : order) {
        composite_[b] = d.inertia[b];
        // Rate of the momentum at udot = 0: I a_bias + v x* (I v).
        hdot += d.inertia[b] * d.aBias[b] + crossForce(d.v[b], d.inertia[b] * d.v[b]);
    }
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const int b = *it;
        const TreeJoint& j = tree.joint(b);
        for (int k = j.uStart; k < j.uStart + j.nu; ++k)
            A_.col(k) = composite_[b] * Vector6d(d.S.col(k));
        if (j.parent > 0) composite_[j.parent] += composite_[b];
    }
    // Move to the mass centre: L_c = L_O - c x P, and dL_c/dt = dL_O/dt - c x dP/dt (cdot x P = 0).
    double mass = 0;
    Eigen::Vector3d mc = Eigen::Vector3d::Zero();
    for (int b : order) {
        mass += d.inertia[b].m;
        mc += d.inertia[b].h;
    }
    c_ = mc / mass;
    const Eigen::VectorXd& u = data.u;
    for (int k = 0; k < A_.cols(); ++k)
        J_.col(k) = A_.col(k).head<3>() - c_.cross(Eigen::Vector3d(A_.col(k).tail<3>()));
    P_ = A_.bottomRows<3>() * u;
    xdot_ = J_ * u;
    x_ = xdot_;
    jdotu_ = hdot.head<3>() - c_.cross(Eigen::Vector3d(hdot.tail<3>()));
}

}  // namespace neuromech
