// Operational-space quantities of one task (Khatib 1987) on the L^T D L factors of M.
#include "neuromech/control/operational_space.hpp"

#include <cassert>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/dynamics.hpp"

namespace neuromech {

void computeControlDynamics(const Model& model, Data& data) {
    if (!data.tree.velocityValid)
        fail(
            "computeControlDynamics needs velocities: call setState(q, u) after the last "
            "setPosition(q)");
    const RigidBodyTree& tree = model.tree();
    compositeRigidBody(tree, data.tree, data.M);
    factorMassMatrix(tree, data.tree, data.M);
    inverseDynamics(tree, data.tree, nullptr, true, false, nullptr, data.bias);
    inverseDynamics(tree, data.tree, nullptr, false, true, nullptr, data.gravity);
}

void solveMassMatrixColumns(const Model& model, const Data& data, Eigen::Ref<Eigen::MatrixXd> X) {
    assert(data.tree.factorValid);
    // M = L^T D L (Featherstone 2008, sec. 6.5), applied to all columns at once.
    const std::vector<int>& lambda = model.tree().dofParent();
    const Eigen::MatrixXd& L = data.tree.LD;
    const int n = model.nu();
    for (int i = n - 1; i >= 0; --i)
        for (int j = lambda[i]; j >= 0; j = lambda[j]) X.row(j) -= L(i, j) * X.row(i);
    for (int i = 0; i < n; ++i) X.row(i) /= L(i, i);
    for (int i = 0; i < n; ++i)
        for (int j = lambda[i]; j >= 0; j = lambda[j]) X.row(i) -= L(i, j) * X.row(j);
}

OperationalSpaceData::OperationalSpaceData(const Model& model, int m)
    : lambda(Eigen::MatrixXd::Zero(m, m)),
      lambdaInv(Eigen::MatrixXd::Zero(m, m)),
      minvJt(Eigen::MatrixXd::Zero(model.nu(), m)),
      jbar(Eigen::MatrixXd::Zero(model.nu(), m)),
      nullspace(Eigen::MatrixXd::Identity(model.nu(), model.nu())),
      mu(Eigen::VectorXd::Zero(m)),
      p(Eigen::VectorXd::Zero(m)),
      taskScratch(Eigen::VectorXd::Zero(m)),
      inverse(m) {}

void computeOperationalSpace(const Model& model, Data& data,
                             const Eigen::Ref<const Eigen::MatrixXd>& J,
                             const Eigen::Ref<const Eigen::VectorXd>& jdotu,
                             OperationalSpaceData& os, const PsdInverseOptions& options) {
    const int m = static_cast<int>(os.lambda.rows());
    const int n = model.nu();
    if (J.rows() != m || J.cols() != n)
        fail("computeOperationalSpace: J is ", J.rows(), " x ", J.cols(), "; expected ", m, " x ",
             n);
    checkSize("jdotu", jdotu.size(), m);
    if (!data.tree.factorValid)
        fail("computeOperationalSpace needs the factors of M: call computeControlDynamics first");
    os.minvJt = J.transpose();
    solveMassMatrixColumns(model, data, os.minvJt);
    os.lambdaInv.noalias() = J * os.minvJt;
    os.rank = os.inverse.compute(os.lambdaInv, os.lambda, options);
    os.jbar.noalias() = os.minvJt * os.lambda;
    os.nullspace.setIdentity();
    os.nullspace.noalias() -= os.jbar * J;
    // J M^-1 b = (M^-1 J^T)^T b (M symmetric), likewise for g.
    os.taskScratch.noalias() = os.minvJt.transpose() * data.bias;
    os.taskScratch -= jdotu;
    os.mu.noalias() = os.lambda * os.taskScratch;
    os.taskScratch.noalias() = os.minvJt.transpose() * data.gravity;
    os.p.noalias() = os.lambda * os.taskScratch;
}

void computeOperationalSpace(const Model& model, Data& data, const Task& task,
                             OperationalSpaceData& os, const PsdInverseOptions& options) {
    computeOperationalSpace(model, data, task.jacobian(), task.jdotU(), os, options);
}

void calcTaskForce(const OperationalSpaceData& os, const Eigen::Ref<const Eigen::VectorXd>& xdd,
                   Eigen::Ref<Eigen::VectorXd> F) {
    checkSize("xdd", xdd.size(), os.lambda.rows());
    checkSize("F", F.size(), os.lambda.rows());
    F.noalias() = os.lambda * xdd;
    F += os.mu + os.p;
}

}  // namespace neuromech
