// Forward kinematics of the rigid-body tree: joint models with Simbody's mobilizer definitions,
// then body transforms, motion subspaces, velocities and bias accelerations in ground Plücker
// coordinates (Featherstone 2008, ch. 4 and sec. 5.3).
#include <cmath>

#include "neuromech/multibody/rigid_body_tree.hpp"

namespace neuromech {

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

Mat3 rotX(double a) {
    const double c = std::cos(a), s = std::sin(a);
    Mat3 R;
    R << 1, 0, 0, 0, c, -s, 0, s, c;
    return R;
}
Mat3 rotY(double a) {
    const double c = std::cos(a), s = std::sin(a);
    Mat3 R;
    R << c, 0, s, 0, 1, 0, -s, 0, c;
    return R;
}
Mat3 rotZ(double a) {
    const double c = std::cos(a), s = std::sin(a);
    Mat3 R;
    R << c, -s, 0, s, c, 0, 0, 0, 1;
    return R;
}
// Body-fixed X-Y-Z sequence Rx(a0) Ry(a1) Rz(a2) (Simbody setRotationToBodyFixedXYZ).
Mat3 bodyFixedXYZ(const double* a) {
    const double c0 = std::cos(a[0]), s0 = std::sin(a[0]);
    const double c1 = std::cos(a[1]), s1 = std::sin(a[1]);
    const double c2 = std::cos(a[2]), s2 = std::sin(a[2]);
    Mat3 R;
    R << c1 * c2, -c1 * s2, s1,                                     //
        s0 * s1 * c2 + c0 * s2, -s0 * s1 * s2 + c0 * c2, -s0 * c1,  //
        -c0 * s1 * c2 + s0 * s2, c0 * s1 * s2 + s0 * c2, c0 * c1;
    return R;
}
// Rotation by `angle` about the unit vector k (Rodrigues; Simbody Rotation(angle, UnitVec3)).
Mat3 rotAxis(double angle, const Vec3& k) {
    if (angle == 0.0) return Mat3::Identity();  // what the formula gives, without sin and cos
    const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
    Mat3 R;
    R << t * k.x() * k.x() + c, t * k.x() * k.y() - s * k.z(), t * k.x() * k.z() + s * k.y(),
        t * k.x() * k.y() + s * k.z(), t * k.y() * k.y() + c, t * k.y() * k.z() - s * k.x(),
        t * k.x() * k.z() - s * k.y(), t * k.y() * k.z() + s * k.x(), t * k.z() * k.z() + c;
    return R;
}

void setColumn(Matrix6Xd& H, int col, const Vec3& w, const Vec3& v) {
    H.col(col).head<3>() = w;
    H.col(col).tail<3>() = v;
}

// The mobilizer as defined (frames F0, M0): X_F0M0(q) into (R0, p0) and the hinge matrix
// H_F0M0 (columns: angular velocity; velocity of M0's origin, both in F0) into d.H0.
void definedPosition(const TreeJoint& j, const double* q, RigidBodyTreeData& d, Mat3& R0,
                     Vec3& p0) {
    const int u0 = j.uStart;
    const Vec3 zero = Vec3::Zero();
    R0.setIdentity();
    p0.setZero();
    switch (j.type) {
        case JointModel::Weld:
            break;
        case JointModel::Pin:  // Simbody RBNodeTorsion: rotation about z
            R0 = rotZ(q[0]);
            setColumn(d.H0, u0, Vec3::UnitZ(), zero);
            break;
        case JointModel::Slider:  // Simbody RBNodeSlider: translation along x
            p0.x() = q[0];
            setColumn(d.H0, u0, zero, Vec3::UnitX());
            break;
        case JointModel::Universal:  // Simbody RBNodeUJoint: body-fixed x then y
            R0 = rotX(q[0]) * rotY(q[1]);
            setColumn(d.H0, u0, Vec3::UnitX(), zero);
            setColumn(d.H0, u0 + 1, R0.col(1), zero);
            break;
        case JointModel::Planar:  // Simbody RBNodePlanar: rotation about z, translation in x-y
            R0 = rotZ(q[0]);
            p0 << q[1], q[2], 0.0;
            setColumn(d.H0, u0, Vec3::UnitZ(), zero);
            setColumn(d.H0, u0 + 1, zero, Vec3::UnitX());
            setColumn(d.H0, u0 + 2, zero, Vec3::UnitY());
            break;
        case JointModel::Gimbal: {  // Simbody RBNodeGimbal: body-fixed XYZ, u = qdot
            R0 = bodyFixedXYZ(q);
            const double c0 = std::cos(q[0]), s0 = std::sin(q[0]);
            const double c1 = std::cos(q[1]), s1 = std::sin(q[1]);
            setColumn(d.H0, u0, Vec3::UnitX(), zero);
            setColumn(d.H0, u0 + 1, Vec3(0, c0, s0), zero);
            setColumn(d.H0, u0 + 2, Vec3(s1, -s0 * c1, c0 * c1), zero);
            break;
        }
        case JointModel::Ball:  // Simbody RBNodeBall in Euler-angle mode: u = w_FM in F
            R0 = bodyFixedXYZ(q);
            for (int k = 0; k < 3; ++k) setColumn(d.H0, u0 + k, Vec3::Unit(k), zero);
            break;
        case JointModel::Free:  // Simbody RBNodeFree in Euler-angle mode: u = (w_FM, v_FM) in F
            R0 = bodyFixedXYZ(q);
            p0 << q[3], q[4], q[5];
            for (int k = 0; k < 3; ++k) {
                setColumn(d.H0, u0 + k, Vec3::Unit(k), zero);
                setColumn(d.H0, u0 + 3 + k, zero, Vec3::Unit(k));
            }
            break;
        case JointModel::Custom: {
            // Simbody MobilizedBody::FunctionBased (FunctionBasedImpl::calcMobilizerTransformFromQ
            // and CacheInfo::buildH): R = R(f0, a0) R(f1, a1) R(f2, a2), p = sum f_{3+i} t_i.
            const int b = j.body;
            Vector6d& sc = d.customValues[b];
            Vector6d& d2 = d.customD2[b];
            Eigen::Matrix<double, 6, 6>& Fq = d.customFq[b];
            Fq.setZero();
            double ev[3];
            for (int a = 0; a < 6; ++a) {
                const int c = j.coordinate[a];
                if (c < 0) {  // a constant: its value was taken at build time
                    sc[a] = j.constantValue[a];
                    d2[a] = 0.0;
                    continue;
                }
                j.functions[a].evaluate(q[c], ev);
                sc[a] = ev[0];
                d2[a] = ev[2];
                Fq(a, c) = ev[1];
            }
            const Mat3 Ra = rotAxis(sc[0], j.axesRot.col(0));
            const Mat3 Rb = rotAxis(sc[1], j.axesRot.col(1));
            const Mat3 Rab = Ra * Rb;
            R0.noalias() = Rab * rotAxis(sc[2], j.axesRot.col(2));
            p0 = sc[3] * j.axesTrans.col(0) + sc[4] * j.axesTrans.col(1) +
                 sc[5] * j.axesTrans.col(2);
            // W = [a0, R(f0) a1, R(f0) R(f1) a2] maps the angle rates to the angular velocity, as
            // in buildHdot (kept for the velocity stage). buildH evaluates only the functions of a
            // coordinate: there an axis with a constant function enters W with angle 0 (as in
            // Simbody, whatever the constant).
            Mat3& W = d.customW[b];
            W.col(0) = j.axesRot.col(0);
            W.col(1) = Ra * j.axesRot.col(1);
            W.col(2) = Rab * j.axesRot.col(2);
            Mat3 WH = W;
            if (j.coordinate[0] < 0 || j.coordinate[1] < 0) {
                const Mat3 I = Mat3::Identity();
                const Mat3 R1 = j.coordinate[0] >= 0 ? Ra : I;
                const Mat3 R2 = R1 * (j.coordinate[1] >= 0 ? Rb : I);
                WH.col(1) = R1 * j.axesRot.col(1);
                WH.col(2) = R2 * j.axesRot.col(2);
            }
            for (int k = 0; k < j.nu; ++k)
                setColumn(d.H0, u0 + k, WH * Fq.block<3, 1>(0, k),
                          j.axesTrans * Fq.block<3, 1>(3, k));
            break;
        }
    }
}

// HDot_F0M0 * u of the mobilizer as defined, in F0 (Simbody's calcAcrossJointVelocityJacobianDot).
Vector6d definedHDotU(const TreeJoint& j, const double* q, const double* u,
                      const RigidBodyTreeData& d) {
    Vector6d hd = Vector6d::Zero();
    const int u0 = j.uStart;
    switch (j.type) {
        case JointModel::Universal: {
            // HDot col 1 = w_F0M0 x R_F0M0.y; R.y is H0's second angular column.
            const Vec3 w = d.H0.block<3, 1>(0, u0) * u[0] + d.H0.block<3, 1>(0, u0 + 1) * u[1];
            hd.head<3>() = w.cross(d.H0.block<3, 1>(0, u0 + 1)) * u[1];
            break;
        }
        case JointModel::Gimbal: {
            const double c0 = std::cos(q[0]), s0 = std::sin(q[0]);
            const double c1 = std::cos(q[1]), s1 = std::sin(q[1]);
            const double dc0 = -s0 * u[0], dc1 = -s1 * u[1], ds0 = c0 * u[0], ds1 = c1 * u[1];
            hd.head<3>() = Vec3(0, dc0, ds0) * u[1] +
                           Vec3(ds1, -ds0 * c1 - s0 * dc1, dc0 * c1 + c0 * dc1) * u[2];
            break;
        }
        case JointModel::Custom: {
            // Simbody FunctionBasedImpl CacheInfo::buildHdot, reproduced as it is: W from the
            // function values (constants included), Wdot = [0, V1 x W1, V2 x W2] with V1 the
            // angular velocity of h*(u0, 0, ...) and V2 that of h*(u with u2 = 0).
            const int b = j.body, n = j.nu;
            const Vector6d& d2 = d.customD2[b];
            const Eigen::Matrix<double, 6, 6>& Fq = d.customFq[b];
            const Mat3& W = d.customW[b];
            Vec3 V1 = d.H0.block<3, 1>(0, u0) * u[0];
            Vec3 V2 = Vec3::Zero();
            for (int k = 0; k < n; ++k)
                if (!(n > 2 && k == 2)) V2 += d.H0.block<3, 1>(0, u0 + k) * u[k];
            Mat3 Wdot;
            Wdot.col(0).setZero();
            Wdot.col(1) = V1.cross(W.col(1));
            Wdot.col(2) = V2.cross(W.col(2));
            // Fq u and Fqdot u, with Fqdot(a, c) = f_a'' u_c for the coordinate c of axis a.
            Vector6d fqu = Vector6d::Zero(), fqdu = Vector6d::Zero();
            for (int a = 0; a < 6; ++a) {
                const int c = j.coordinate[a];
                if (c < 0) continue;
                fqu[a] = Fq(a, c) * u[c];
                fqdu[a] = d2[a] * u[c] * u[c];
            }
            hd.head<3>() = Wdot * fqu.head<3>() + W * fqdu.head<3>();
            hd.tail<3>() = j.axesTrans * fqdu.tail<3>();
            break;
        }
        default:
            break;  // Weld, Pin, Slider, Planar, Ball, Free: H_F0M0 is constant
    }
    return hd;
}

}  // namespace

void forwardKinematics(const RigidBodyTree& tree, RigidBodyTreeData& d, const double* q) {
    for (int b : tree.order()) {
        const TreeJoint& j = tree.joint(b);
        const int pb = j.parent, u0 = j.uStart, n = j.nu;
        const double* qj = q + u0;
        Mat3 R0;
        Vec3 p0;
        definedPosition(j, qj, d, R0, p0);
        Mat3& R_FM = d.R_FM[b];
        Vec3& p_FM = d.p_FM[b];
        if (!j.reversed) {
            R_FM = R0;
            p_FM = p0;
            d.H.middleCols(u0, n) = d.H0.middleCols(u0, n);
        } else {
            // Reversed mobilizer: X_FM = ~X_MF; H_FM_w = -R_FM H_MF_w,
            // H_FM_v = -p_FM x H_FM_w - R_FM H_MF_v (Simbody calcReverseMobilizerH_FM).
            R_FM = R0.transpose();
            p_FM = -(R_FM * p0);
            for (int k = u0; k < u0 + n; ++k) {
                const Vec3 w = -(R_FM * d.H0.block<3, 1>(0, k));
                d.H.block<3, 1>(0, k) = w;
                d.H.block<3, 1>(3, k) = -p_FM.cross(w) - R_FM * d.H0.block<3, 1>(3, k);
            }
        }
        // X_GF = X_GP X_PF, X_GM = X_GF X_FM, X_GB = X_GM X_MB (Featherstone 2008, sec. 4.1).
        const Mat3& R_GP = d.R[pb];
        const Vec3& p_GP = d.p[pb];
        Mat3& R_GF = d.R_GF[b];
        Vec3& p_GF = d.p_GF[b];
        if (j.identityR_PF)
            R_GF = R_GP;
        else
            R_GF.noalias() = R_GP * j.R_PF;
        p_GF.noalias() = p_GP + R_GP * j.p_PF;
        const Mat3 R_GM = R_GF * R_FM;
        const Vec3 p_GM = p_GF + R_GF * p_FM;
        if (j.identityR_MB)
            d.R[b] = R_GM;
        else
            d.R[b].noalias() = R_GM * j.R_MB;
        d.p[b].noalias() = p_GM + R_GM * j.p_MB;
        // Motion subspace in ground Plücker coordinates: the twist of M relative to F, moved from
        // M's origin to the ground origin (Featherstone 2008, sec. 2.8 and 4.4).
        for (int k = u0; k < u0 + n; ++k) {
            const Vec3 w = R_GF * d.H.block<3, 1>(0, k);
            d.S.block<3, 1>(0, k) = w;
            d.S.block<3, 1>(3, k) = R_GF * d.H.block<3, 1>(3, k) + p_GM.cross(w);
        }
    }
    d.positionValid = true;
    d.inertiaValid = false;
    d.velocityValid = false;
    d.factorValid = false;
}

void updateBodyInertias(const RigidBodyTree& tree, RigidBodyTreeData& d) {
    if (d.inertiaValid) return;
    // Body inertia about the ground origin (Featherstone 2008, sec. 2.13): rotate the central
    // inertia to ground, then shift it from the mass center c to the origin.
    for (int b : tree.order()) {
        const TreeJoint& j = tree.joint(b);
        SpatialInertia& I = d.inertia[b];
        const Mat3& R = d.R[b];
        const Vec3 c = d.p[b] + R * j.com;
        I.m = j.mass;
        I.h = j.mass * c;
        I.Io.noalias() = R * j.inertiaCom * R.transpose();
        I.Io += j.mass * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
    }
    d.inertiaValid = true;
}

void forwardVelocities(const RigidBodyTree& tree, RigidBodyTreeData& d, const double* q,
                       const double* u) {
    for (int b : tree.order()) {
        const TreeJoint& j = tree.joint(b);
        const int pb = j.parent, u0 = j.uStart, n = j.nu;
        const Vector6d& vp = d.v[pb];
        if (n == 0) {
            d.v[b] = vp;
            d.aBias[b] = d.aBias[pb];
            continue;
        }
        Vector6d vJ = Vector6d::Zero(), V_FM = Vector6d::Zero();
        for (int k = 0; k < n; ++k) {
            vJ += d.S.col(u0 + k) * u[u0 + k];
            V_FM += d.H.col(u0 + k) * u[u0 + k];
        }
        d.v[b] = vp + vJ;  // Featherstone 2008, sec. 5.3: v_i = v_p + S_i qdot_i
        // HDot_FM u in F (reversed: Simbody calcReverseMobilizerHDot_FM applied to u).
        Vector6d hd = definedHDotU(j, q + u0, u + u0, d);
        const Vec3& p_FM = d.p_FM[b];
        const Vec3 w = V_FM.head<3>(), vl = V_FM.tail<3>();
        if (j.reversed) {
            const Mat3& R_FM = d.R_FM[b];
            const Vec3 hw = w.cross(w) - R_FM * hd.head<3>();
            const Vec3 hv = w.cross(vl) - R_FM * hd.tail<3>() -
                            (p_FM.cross(hw) + vl.cross(w) - w.cross(p_FM.cross(w)));
            hd.head<3>() = hw;
            hd.tail<3>() = hv;
        }
        // d/dt of S_F u in F, the twist at F's origin: (HDot_w u; HDot_v u - HDot_w u x p_FM
        // - w_FM x v_FM); then to ground, plus v_p x v_J (the c_J + v_i x v_J term of the RNEA,
        // Featherstone 2008, sec. 5.3; Sdot = v x S for vectors fixed in a moving frame,
        // sec. 2.10).
        const Vec3 cw = hd.head<3>();
        const Vec3 cv = hd.tail<3>() - cw.cross(p_FM) - w.cross(vl);
        const Mat3& R_GF = d.R_GF[b];
        Vector6d c;
        c.head<3>() = R_GF * cw;
        c.tail<3>() = R_GF * cv + d.p_GF[b].cross(c.head<3>());
        d.aBias[b] = d.aBias[pb] + c + crossMotion(vp, vJ);
    }
    d.velocityValid = true;
}

}  // namespace neuromech
