#include "neuromech/multibody/rigid_body_tree.hpp"

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {
int jointDofs(JointModel t) {
    switch (t) {
        case JointModel::Weld:
            return 0;
        case JointModel::Pin:
        case JointModel::Slider:
            return 1;
        case JointModel::Universal:
            return 2;
        case JointModel::Planar:
        case JointModel::Gimbal:
        case JointModel::Ball:
            return 3;
        case JointModel::Free:
            return 6;
        case JointModel::Custom:
            return -1;
    }
    return -1;
}
}  // namespace

RigidBodyTree::RigidBodyTree(int numBodies, int nu, const Eigen::Vector3d& gravity)
    : joints_(numBodies), added_(numBodies, false), nu_(nu), gravity_(gravity) {
    if (numBodies < 1 || nu < 0) fail("RigidBodyTree: ", numBodies, " bodies and ", nu, " speeds");
    added_[0] = true;
    order_.reserve(numBodies - 1);
}

void RigidBodyTree::addJoint(TreeJoint j) {
    const int nb = numBodies();
    if (j.body < 1 || j.body >= nb) fail("RigidBodyTree: body index ", j.body, " out of range");
    if (added_[j.body]) fail("RigidBodyTree: body ", j.body, " has two joints");
    if (j.parent < 0 || j.parent >= nb || !added_[j.parent])
        fail("RigidBodyTree: the parent ", j.parent, " of body ", j.body,
             " is not in the tree yet");
    const int expected = jointDofs(j.type);
    if ((expected >= 0 && j.nu != expected) ||
        (j.type == JointModel::Custom && (j.nu < 1 || j.nu > 6)))
        fail("RigidBodyTree: body ", j.body, " has a joint with ", j.nu, " speeds");
    int next = 0;
    for (int b : order_) next += joints_[b].nu;
    if (j.uStart != next)
        fail("RigidBodyTree: the speeds of body ", j.body, " start at ", j.uStart, "; expected ",
             next);
    if (j.uStart + j.nu > nu_) fail("RigidBodyTree: more speeds than the ", nu_, " declared");
    if (j.type == JointModel::Custom)
        for (int a = 0; a < 6; ++a)
            if (j.coordinate[a] < -1 || j.coordinate[a] >= j.nu)
                fail("RigidBodyTree: body ", j.body, " axis ", a, " uses local speed ",
                     j.coordinate[a]);
    j.identityR_PF = j.R_PF == Eigen::Matrix3d::Identity();
    j.identityR_MB = j.R_MB == Eigen::Matrix3d::Identity();
    for (int a = 0; a < 6; ++a)
        j.constantValue[a] = j.coordinate[a] < 0 ? j.functions[a].value(0.0) : 0.0;
    added_[j.body] = true;
    order_.push_back(j.body);
    totalMass_ += j.mass;
    joints_[j.body] = std::move(j);
}

void RigidBodyTree::finalize() {
    const int nb = numBodies();
    for (int b = 1; b < nb; ++b)
        if (!added_[b]) fail("RigidBodyTree: body ", b, " has no joint");
    int total = 0;
    for (int b : order_) total += joints_[b].nu;
    if (total != nu_) fail("RigidBodyTree: the joints have ", total, " speeds; expected ", nu_);
    // DoF parent array (Featherstone 2008, sec. 6.5): within a joint k-1, else the last speed of
    // the nearest ancestor that has speeds.
    dofParent_.assign(nu_, -1);
    dofBody_.assign(nu_, 0);
    for (int b : order_) {
        const TreeJoint& j = joints_[b];
        int anc = -1;
        for (int a = j.parent; a > 0 && anc < 0; a = joints_[a].parent)
            if (joints_[a].nu > 0) anc = joints_[a].uStart + joints_[a].nu - 1;
        for (int k = 0; k < j.nu; ++k) {
            dofParent_[j.uStart + k] = k == 0 ? anc : j.uStart + k - 1;
            dofBody_[j.uStart + k] = b;
        }
    }
}

RigidBodyTreeData::RigidBodyTreeData(const RigidBodyTree& tree) {
    const int nb = tree.numBodies(), nu = tree.nu();
    R.assign(nb, Eigen::Matrix3d::Identity());
    p.assign(nb, Eigen::Vector3d::Zero());
    R_GF.assign(nb, Eigen::Matrix3d::Identity());
    p_GF.assign(nb, Eigen::Vector3d::Zero());
    R_FM.assign(nb, Eigen::Matrix3d::Identity());
    p_FM.assign(nb, Eigen::Vector3d::Zero());
    inertia.assign(nb, SpatialInertia());
    H0.setZero(6, nu);
    H.setZero(6, nu);
    S.setZero(6, nu);
    customValues.assign(nb, Vector6d::Zero());
    customFq.assign(nb, Eigen::Matrix<double, 6, 6>::Zero());
    customD2.assign(nb, Vector6d::Zero());
    customW.assign(nb, Eigen::Matrix3d::Identity());
    v.assign(nb, Vector6d::Zero());
    aBias.assign(nb, Vector6d::Zero());
    a.assign(nb, Vector6d::Zero());
    f.assign(nb, Vector6d::Zero());
    composite.assign(nb, SpatialInertia());
    LD.setZero(nu, nu);
}

}  // namespace neuromech
