// Inverse dynamics of the rigid-body tree by the recursive Newton-Euler algorithm, and the
// transpose of the system Jacobian, in ground Plücker coordinates (Featherstone 2008, sec. 5.3).
#include "neuromech/multibody/rigid_body_tree.hpp"

namespace neuromech {

namespace {
// Body force row (torque at the body origin; force), in ground -> Plücker force about the ground
// origin.
Vector6d pluckerForce(const BodyForces& F, int b, const Eigen::Vector3d& origin) {
    Vector6d f;
    const Eigen::Vector3d force(F(b, 3), F(b, 4), F(b, 5));
    f.head<3>() = Eigen::Vector3d(F(b, 0), F(b, 1), F(b, 2)) + origin.cross(force);
    f.tail<3>() = force;
    return f;
}

// Backward pass: tau_i = S_i^T f_i, f_parent += f_i (Featherstone 2008, sec. 5.3).
void backward(const RigidBodyTree& tree, RigidBodyTreeData& d, Eigen::Ref<Eigen::VectorXd> out) {
    const std::vector<int>& order = tree.order();
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const int b = *it;
        const TreeJoint& j = tree.joint(b);
        for (int k = j.uStart; k < j.uStart + j.nu; ++k) out[k] = d.S.col(k).dot(d.f[b]);
        if (j.parent > 0) d.f[j.parent] += d.f[b];
    }
}
}  // namespace

void inverseDynamics(const RigidBodyTree& tree, RigidBodyTreeData& d, const double* udot,
                     bool withVelocity, bool withGravity, const BodyForces* external,
                     Eigen::Ref<Eigen::VectorXd> tau) {
    // Forward pass: a_i = a_p + S_i udot_i (+ c_i), with gravity as a base acceleration -g
    // (Featherstone 2008, sec. 5.3); f_i = I_i a_i + v_i x* I_i v_i - f_ext,i.
    updateBodyInertias(tree, d);
    d.a[0].setZero();
    if (withGravity) d.a[0].tail<3>() = -tree.gravity();
    for (int b : tree.order()) {
        const TreeJoint& j = tree.joint(b);
        Vector6d& a = d.a[b];
        a = d.a[j.parent];
        if (udot)
            for (int k = j.uStart; k < j.uStart + j.nu; ++k) a += d.S.col(k) * udot[k];
        const SpatialInertia& I = d.inertia[b];
        if (withVelocity) {
            const Vector6d& v = d.v[b];
            d.f[b] = I * (a + d.aBias[b]) + crossForce(v, I * v);
        } else {
            d.f[b] = I * a;
        }
        if (external) d.f[b] -= pluckerForce(*external, b, d.p[b]);
    }
    backward(tree, d, tau);
}

void bodyForcesToGeneralized(const RigidBodyTree& tree, RigidBodyTreeData& d, const BodyForces& F,
                             Eigen::Ref<Eigen::VectorXd> out) {
    for (int b : tree.order()) d.f[b] = pluckerForce(F, b, d.p[b]);
    backward(tree, d, out);
}

}  // namespace neuromech
