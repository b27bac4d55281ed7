// Tests of AngularMomentumTask (control/angular_momentum_task.cpp) on gait2392 (23 DoF) and the
// 19-DoF balance model: L = J u against the sum over bodies of I_i w_i + m_i (c_i - c) x v_i;
// Jdot u against central differences of J u along q + t u; and the identity that internal
// (joint) torques and gravity leave the angular momentum about the mass centre unchanged:
// J qdd + Jdot u = 0 for forward dynamics of the free-floating model.
#include "control_fixtures.hpp"
#include "neuromech/control/angular_momentum_task.hpp"
#include "neuromech/control/support_consistent.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

// Angular momentum about the mass centre by its definition, body by body.
Eigen::Vector3d angularMomentumByBodies(const Model& m, const Data& data) {
    const RigidBodyTree& tree = m.tree();
    const RigidBodyTreeData& d = data.tree;
    double mass = 0;
    Eigen::Vector3d mc = Eigen::Vector3d::Zero();
    for (int b = 1; b < tree.numBodies(); ++b) {
        const TreeJoint& j = tree.joint(b);
        mass += j.mass;
        mc += j.mass * (d.p[b] + d.R[b] * j.com);
    }
    const Eigen::Vector3d c = mc / mass;
    Eigen::Vector3d L = Eigen::Vector3d::Zero();
    for (int b = 1; b < tree.numBodies(); ++b) {
        const TreeJoint& j = tree.joint(b);
        const Eigen::Vector3d w = d.v[b].head<3>();
        const Eigen::Vector3d ci = d.p[b] + d.R[b] * j.com;
        const Eigen::Vector3d vi = stationVelocity(d, b, j.com);
        L += d.R[b] * j.inertiaCom * d.R[b].transpose() * w + j.mass * (ci - c).cross(vi);
    }
    return L;
}

}  // namespace

TEST(AngularMomentumTask, MomentumAndRateMatchDefinitionAndFiniteDifferences) {
    NM_REQUIRE_MODEL(full, kGait2392);
    NM_REQUIRE_BALANCE_MODEL(red);
    std::mt19937 rng(41);
    for (const ModelPtr& m : {full, red}) {
        AngularMomentumTask task(*m);
        Data data(*m);
        const Eigen::VectorXd q = randomPose(*m, rng), u = randomVector(m->nu(), rng);
        setState(*m, data, q, u);
        task.update(*m, data);
        const Eigen::Vector3d L = angularMomentumByBodies(*m, data);
        const double s = std::max(1.0, L.cwiseAbs().maxCoeff());
        EXPECT_LT((task.velocity() - L).cwiseAbs().maxCoeff() / s, 1e-12);
        EXPECT_LT((task.jacobian() * u - L).cwiseAbs().maxCoeff() / s, 1e-12);
        EXPECT_EQ(task.position(), task.velocity());
        // Jdot u by differences of J u along the motion.
        const double h = 1e-6;
        setState(*m, data, q + h * u, u);
        task.update(*m, data);
        const Eigen::MatrixXd Jp = task.jacobian();
        setState(*m, data, q - h * u, u);
        task.update(*m, data);
        const Eigen::Vector3d aFd = (Jp - task.jacobian()) * u / (2 * h);
        setState(*m, data, q, u);
        task.update(*m, data);
        const double as = std::max(1.0, aFd.cwiseAbs().maxCoeff());
        EXPECT_LT((task.jdotU() - aFd).cwiseAbs().maxCoeff() / as, 1e-6);
        // Centre of mass and linear momentum against the CoM task's kernel.
        computeCenterOfMass(*m, data);
        EXPECT_LT((task.centerOfMass() - data.com).norm(), 1e-12);
        EXPECT_LT((task.linearMomentum() - m->totalMass() * data.comJacobian * u).norm(), 1e-9);
    }
}

TEST(AngularMomentumTask, JointTorquesAndGravityConserveTheMomentumOfTheFreeModel) {
    NM_REQUIRE_MODEL(full, kGait2392);
    NM_REQUIRE_BALANCE_MODEL(red);
    std::mt19937 rng(42);
    for (const ModelPtr& m : {full, red}) {
        AngularMomentumTask task(*m);
        Data data(*m);
        setState(*m, data, randomPose(*m, rng), randomVector(m->nu(), rng));
        // Random torques on the joints, none on the free pelvis joint.
        Eigen::VectorXd tau = randomVector(m->nu(), rng, 50.0);
        for (int i : floatingBaseDofs(*m)) tau[i] = 0;
        computeForwardDynamics(*m, data, tau);
        task.update(*m, data);
        const Eigen::Vector3d Ldot = task.jacobian() * data.qdd + task.jdotU();
        const Eigen::Vector3d terms = (task.jacobian() * data.qdd).cwiseAbs();
        EXPECT_LT(Ldot.cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, terms.maxCoeff()))
            << Ldot.transpose() << " against terms of " << terms.transpose();
    }
}

TEST(AngularMomentumTask, RequiresVelocities) {
    NM_REQUIRE_BALANCE_MODEL(m);
    AngularMomentumTask task(*m);
    Data data(*m);
    setPosition(*m, data, m->defaultQ());
    EXPECT_THROW(task.update(*m, data), std::invalid_argument);
}
