// Station, frame and mass-center Jacobians, velocities and Jdot u from the motion subspaces and
// velocities of the rigid-body tree (ground Plücker coordinates, Featherstone 2008, ch. 2: the
// velocity of a body point P is v_O + w x P).
#include "neuromech/multibody/rigid_body_tree.hpp"

namespace neuromech {

using Vec3 = Eigen::Vector3d;

void stationJacobian(const RigidBodyTree& tree, const RigidBodyTreeData& d, int body,
                     const Vec3& station, Eigen::Ref<Eigen::MatrixXd> J) {
    J.setZero();
    const Vec3 pt = d.p[body] + d.R[body] * station;
    for (int a = body; a > 0; a = tree.joint(a).parent) {
        const TreeJoint& j = tree.joint(a);
        for (int k = j.uStart; k < j.uStart + j.nu; ++k)
            J.col(k) = d.S.block<3, 1>(3, k) + d.S.block<3, 1>(0, k).cross(pt);
    }
}

void frameJacobian(const RigidBodyTree& tree, const RigidBodyTreeData& d, int body,
                   Eigen::Ref<Eigen::MatrixXd> J) {
    J.setZero();
    const Vec3& o = d.p[body];
    for (int a = body; a > 0; a = tree.joint(a).parent) {
        const TreeJoint& j = tree.joint(a);
        for (int k = j.uStart; k < j.uStart + j.nu; ++k) {
            J.block<3, 1>(0, k) = d.S.block<3, 1>(0, k);
            J.block<3, 1>(3, k) = d.S.block<3, 1>(3, k) + d.S.block<3, 1>(0, k).cross(o);
        }
    }
}

Vec3 stationVelocity(const RigidBodyTreeData& d, int body, const Vec3& station) {
    const Vec3 pt = d.p[body] + d.R[body] * station;
    const Vector6d& v = d.v[body];
    return v.tail<3>() + v.head<3>().cross(pt);
}

Vec3 stationJdotU(const RigidBodyTreeData& d, int body, const Vec3& station) {
    // Classical acceleration of a body point from the spatial one (Featherstone 2008, sec. 2.11):
    // a_P = a_O + wdot x P + w x (v_O + w x P), at udot = 0.
    const Vec3 pt = d.p[body] + d.R[body] * station;
    const Vector6d& v = d.v[body];
    const Vector6d& a = d.aBias[body];
    const Vec3 w = v.head<3>();
    return a.tail<3>() + a.head<3>().cross(pt) + w.cross(v.tail<3>() + w.cross(pt));
}

void centerOfMass(const RigidBodyTree& tree, RigidBodyTreeData& d, Vec3& com, Eigen::MatrixXd* J,
                  Vec3* velocity, Vec3* jdotu) {
    const double mtot = tree.totalMass();
    const std::vector<int>& order = tree.order();
    Vec3 h = Vec3::Zero(), mv = Vec3::Zero(), ma = Vec3::Zero();
    for (int b : order) {
        // Mass and first moment m c of each body (composite[b] is the scratch for the Jacobian).
        const double m = tree.joint(b).mass;
        const Vec3 hb = m * (d.p[b] + d.R[b] * tree.joint(b).com);
        d.composite[b].m = m;
        d.composite[b].h = hb;
        h += hb;
        if (velocity || jdotu) {
            const Vector6d& v = d.v[b];
            const Vec3 w = v.head<3>();
            const Vec3 p = m * v.tail<3>() + w.cross(hb);  // momentum m v_c
            mv += p;
            if (jdotu) {
                const Vector6d& a = d.aBias[b];
                ma += m * a.tail<3>() + a.head<3>().cross(hb) + w.cross(p);
            }
        }
    }
    com = h / mtot;
    if (velocity) *velocity = mv / mtot;
    if (jdotu) *jdotu = ma / mtot;
    if (!J) return;
    // Column k of body b: (m_sub S_v + S_w x h_sub) / m_total over b's subtree (composite mass
    // and first moment, accumulated leaves to root as in the CRBA).
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const int b = *it;
        const TreeJoint& j = tree.joint(b);
        const SpatialInertia& c = d.composite[b];
        for (int k = j.uStart; k < j.uStart + j.nu; ++k)
            J->col(k) = (c.m * d.S.block<3, 1>(3, k) + d.S.block<3, 1>(0, k).cross(c.h)) / mtot;
        if (j.parent > 0) {
            d.composite[j.parent].m += c.m;
            d.composite[j.parent].h += c.h;
        }
    }
}

}  // namespace neuromech
