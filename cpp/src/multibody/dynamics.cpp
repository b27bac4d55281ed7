#include "neuromech/multibody/dynamics.hpp"

#include <Simbody.h>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/frame_math.hpp"

namespace neuromech {

namespace {
void toEigen(const SimTK::Vector& v, Eigen::Ref<Eigen::VectorXd> out) {
    for (int i = 0; i < v.size(); ++i) out[i] = v[i];
}

// Gravity and (optionally) external loads as Simbody body forces at the body origins.
void fillBodyForces(const Model& model, Data& data, bool gravity, const BodyForces* external) {
    data.sbBodyForces.setToZero();
    const int nb = model.numBodies();
    if (gravity) {
        const SimTK::Vec3 g = toSimTK(model.gravity());
        for (int b = 1; b < nb; ++b) {
            const double m = model.bodyMass(b);
            if (m == 0) continue;
            const SimTK::MobilizedBody& mb = model.mobilizedBody(b);
            const SimTK::Vec3 r = mb.getBodyRotation(data.state) * toSimTK(model.bodyMassCenter(b));
            const SimTK::Vec3 f = m * g;
            data.sbBodyForces[mb.getMobilizedBodyIndex()] += SimTK::SpatialVec(r % f, f);
        }
    }
    if (external) {
        if (external->rows() != nb)
            fail("external body forces have ", external->rows(), " rows; the model has ", nb,
                 " bodies (including ground)");
        for (int b = 1; b < nb; ++b) {
            const auto row = external->row(b);
            if (!row.allFinite()) fail("external force on body '", model.bodyNames()[b], "' is not finite");
            data.sbBodyForces[model.mobilizedBody(b).getMobilizedBodyIndex()] += SimTK::SpatialVec(
                SimTK::Vec3(row[0], row[1], row[2]), SimTK::Vec3(row[3], row[4], row[5]));
        }
    }
}
}  // namespace

void computeMassMatrix(const Model& model, Data& data) {
    model.matter().calcM(data.state, data.sbM);
    const int n = model.nu();
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) data.M(i, j) = data.sbM(i, j);
}

void computeBias(const Model& model, Data& data) {
    data.sbBodyForces.setToZero();
    data.sbMobForces = 0;
    data.sbUdot = 0;
    model.matter().calcResidualForceIgnoringConstraints(data.state, data.sbMobForces,
                                                        data.sbBodyForces, data.sbUdot,
                                                        data.sbResidual);
    toEigen(data.sbResidual, data.bias);
}

void computeGravity(const Model& model, Data& data) {
    fillBodyForces(model, data, true, nullptr);
    // g = -J^T F_gravity
    model.matter().multiplyBySystemJacobianTranspose(data.state, data.sbBodyForces, data.sbTmp);
    for (int i = 0; i < model.nu(); ++i) data.gravity[i] = -data.sbTmp[i];
}

void computeInverseDynamics(const Model& model, Data& data, VectorRef qdd,
                            const BodyForces* external) {
    checkSize("qdd", qdd.size(), model.nu());
    for (int i = 0; i < qdd.size(); ++i) {
        if (!std::isfinite(qdd[i]))
            fail("qdd[", i, "] (coordinate '", model.coordinateNames()[i], "') is not finite");
        data.sbUdot[i] = qdd[i];
    }
    fillBodyForces(model, data, true, external);
    data.sbMobForces = 0;
    model.matter().calcResidualForceIgnoringConstraints(data.state, data.sbMobForces,
                                                        data.sbBodyForces, data.sbUdot,
                                                        data.sbResidual);
    toEigen(data.sbResidual, data.tau);
}

void computeForwardDynamics(const Model& model, Data& data, VectorRef tau,
                            const BodyForces* external) {
    checkSize("tau", tau.size(), model.nu());
    // rhs = tau - b - g + J^T F_ext  =  tau - residual(udot = 0, gravity + external).
    fillBodyForces(model, data, true, external);
    data.sbMobForces = 0;
    data.sbUdot = 0;
    model.matter().calcResidualForceIgnoringConstraints(data.state, data.sbMobForces,
                                                        data.sbBodyForces, data.sbUdot,
                                                        data.sbResidual);
    for (int i = 0; i < model.nu(); ++i) {
        if (!std::isfinite(tau[i]))
            fail("tau[", i, "] (coordinate '", model.coordinateNames()[i], "') is not finite");
        data.sbTmp[i] = tau[i] - data.sbResidual[i];
    }
    model.matter().multiplyByMInv(data.state, data.sbTmp, data.sbUdot);
    toEigen(data.sbUdot, data.qdd);
}

void multiplyByMInv(const Model& model, Data& data, VectorRef v, Eigen::Ref<Eigen::VectorXd> out) {
    checkSize("v", v.size(), model.nu());
    checkSize("out", out.size(), model.nu());
    for (int i = 0; i < v.size(); ++i) data.sbTmp[i] = v[i];
    model.matter().multiplyByMInv(data.state, data.sbTmp, data.sbResidual);
    toEigen(data.sbResidual, out);
}

void multiplyByM(const Model& model, Data& data, VectorRef v, Eigen::Ref<Eigen::VectorXd> out) {
    checkSize("v", v.size(), model.nu());
    checkSize("out", out.size(), model.nu());
    for (int i = 0; i < v.size(); ++i) data.sbTmp[i] = v[i];
    model.matter().multiplyByM(data.state, data.sbTmp, data.sbResidual);
    toEigen(data.sbResidual, out);
}

void addPointForce(const Model& model, const Data& data, BodyForces& forces, int body,
                   const Eigen::Vector3d& pointInBody, const Eigen::Vector3d& forceInGround,
                   const Eigen::Vector3d& torqueInGround) {
    if (body < 0 || body >= model.numBodies())
        failIndex("body index ", body, " out of range [0, ", model.numBodies(), ")");
    if (forces.rows() != model.numBodies()) forces = BodyForces::Zero(model.numBodies(), 6);
    const Eigen::Vector3d r =
        calcBodyTransform(model, data, body).linear() * pointInBody;  // origin -> point, ground
    forces.row(body).head<3>() += (r.cross(forceInGround) + torqueInGround).transpose();
    forces.row(body).tail<3>() += forceInGround.transpose();
}

}  // namespace neuromech
