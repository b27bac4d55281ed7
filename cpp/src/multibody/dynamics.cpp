#include "neuromech/multibody/dynamics.hpp"

#include <cmath>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/rigid_body_tree.hpp"

namespace neuromech {

namespace {
void checkVelocity(const Data& data, const char* what) {
    if (!data.tree.velocityValid)
        fail(what, " needs velocities: call setState(q, u) after the last setPosition(q)");
}

void checkFiniteVector(const char* what, VectorRef v, const Model& model) {
    for (int i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]))
            fail(what, "[", i, "] (coordinate '", model.coordinateNames()[i], "') is not finite");
}

void checkBodyForces(const Model& model, const BodyForces& F, const char* what) {
    const int nb = model.numBodies();
    if (F.rows() != nb)
        fail(what, " have ", F.rows(), " rows; the model has ", nb, " bodies (including ground)");
    for (int b = 1; b < nb; ++b)
        if (!F.row(b).allFinite())
            fail(what, " on body '", model.bodyNames()[b], "' is not finite");
}

// The L^T D L factors of M at the current pose (computed once per pose).
void ensureFactorization(const Model& model, Data& data) {
    if (data.tree.factorValid) return;
    compositeRigidBody(model.tree(), data.tree, data.M);
    factorMassMatrix(model.tree(), data.tree, data.M);
}
}  // namespace

void computeMassMatrix(const Model& model, Data& data) {
    compositeRigidBody(model.tree(), data.tree, data.M);
}

void computeBias(const Model& model, Data& data) {
    checkVelocity(data, "computeBias");
    inverseDynamics(model.tree(), data.tree, nullptr, true, false, nullptr, data.bias);
}

void computeGravity(const Model& model, Data& data) {
    inverseDynamics(model.tree(), data.tree, nullptr, false, true, nullptr, data.gravity);
}

void computeInverseDynamics(const Model& model, Data& data, VectorRef qdd,
                            const BodyForces* external) {
    checkSize("qdd", qdd.size(), model.nu());
    checkFiniteVector("qdd", qdd, model);
    checkVelocity(data, "computeInverseDynamics");
    if (external) checkBodyForces(model, *external, "external body forces");
    inverseDynamics(model.tree(), data.tree, qdd.data(), true, true, external, data.tau);
    if (!model.coordinateForces().empty()) {
        data.scratch.setZero();
        addCoordinateForces(model.coordinateForces(), data.q, data.u, data.scratch);
        data.tau -= data.scratch;
    }
}

void computeForwardDynamics(const Model& model, Data& data, VectorRef tau,
                            const BodyForces* external) {
    checkSize("tau", tau.size(), model.nu());
    checkFiniteVector("tau", tau, model);
    checkVelocity(data, "computeForwardDynamics");
    if (external) checkBodyForces(model, *external, "external body forces");
    // qdd = M^-1 (tau - (b + g - J^T F_ext)): one RNEA at udot = 0, then the factors of M.
    inverseDynamics(model.tree(), data.tree, nullptr, true, true, external, data.scratch);
    data.qdd = tau - data.scratch;
    if (!model.coordinateForces().empty())
        addCoordinateForces(model.coordinateForces(), data.q, data.u, data.qdd);
    ensureFactorization(model, data);
    solveMassMatrix(model.tree(), data.tree, data.qdd);
}

void multiplyByMInv(const Model& model, Data& data, VectorRef v, Eigen::Ref<Eigen::VectorXd> out) {
    checkSize("v", v.size(), model.nu());
    checkSize("out", out.size(), model.nu());
    data.scratch = v;
    ensureFactorization(model, data);
    solveMassMatrix(model.tree(), data.tree, data.scratch);
    out = data.scratch;
}

void multiplyByM(const Model& model, Data& data, VectorRef v, Eigen::Ref<Eigen::VectorXd> out) {
    checkSize("v", v.size(), model.nu());
    checkSize("out", out.size(), model.nu());
    data.scratch = v;
    inverseDynamics(model.tree(), data.tree, data.scratch.data(), false, false, nullptr, out);
}

void multiplyBySystemJacobianTranspose(const Model& model, Data& data, const BodyForces& forces,
                                       Eigen::Ref<Eigen::VectorXd> out) {
    checkSize("out", out.size(), model.nu());
    checkBodyForces(model, forces, "body forces");
    bodyForcesToGeneralized(model.tree(), data.tree, forces, out);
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
