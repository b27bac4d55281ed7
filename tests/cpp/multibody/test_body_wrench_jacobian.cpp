// J_b^T w along one body's chain against the whole-tree J^T (multiplyBySystemJacobianTranspose,
// itself checked against Simbody in test_rigid_body_tree.cpp) and against virtual power
// (u . J_b^T w = w . V_b, V_b the body's spatial velocity).
#include <gtest/gtest.h>

#include <random>

#include "../allocation_counter.hpp"
#include "../test_support.hpp"
#include "neuromech/multibody/body_wrench_jacobian.hpp"
#include "neuromech/multibody/dynamics.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {
void checkModel(const Model& m) {
    std::mt19937 rng(5);
    Data data(m);
    const int nu = m.nu();
    for (int trial = 0; trial < 3; ++trial) {
        const Eigen::VectorXd q = randomPose(m, rng), u = randomVector(nu, rng);
        setState(m, data, q, u);
        for (int b = 1; b < m.numBodies(); ++b) {
            const Eigen::Vector3d p = randomVector(3, rng, 0.3), f = randomVector(3, rng, 100.0),
                                  t = randomVector(3, rng, 10.0);
            const Eigen::Vector3d pg = calcStationPosition(m, data, b, p);
            Vector6d w = calcPluckerForce(pg, f);
            w.head<3>() += t;
            const Eigen::VectorXd start = randomVector(nu, rng);
            Eigen::VectorXd out = start;
            addBodyWrenchGeneralizedForces(m, data, b, w, out);
            BodyForces F = BodyForces::Zero(m.numBodies(), 6);
            addPointForce(m, data, F, b, p, f, t);
            Eigen::VectorXd ref(nu);
            multiplyBySystemJacobianTranspose(m, data, F, ref);
            EXPECT_LE((out - start - ref).cwiseAbs().maxCoeff(),
                      1e-12 * (1.0 + ref.cwiseAbs().maxCoeff()))
                << m.bodyNames()[b];
            EXPECT_NEAR((out - start).dot(u), w.dot(data.tree.v[b]),
                        1e-11 * (1.0 + w.cwiseAbs().sum() * data.tree.v[b].cwiseAbs().sum()))
                << m.bodyNames()[b];
        }
    }
    // Ground takes no generalized force; the kernel allocates nothing.
    Eigen::VectorXd out = Eigen::VectorXd::Zero(nu);
    addBodyWrenchGeneralizedForces(m, data, 0, Vector6d::Ones(), out);
    EXPECT_EQ(out.cwiseAbs().maxCoeff(), 0.0);
    startAllocationCount();
    for (int b = 0; b < m.numBodies(); ++b)
        addBodyWrenchGeneralizedForces(m, data, b, Vector6d::Ones(), out);
    EXPECT_EQ(stopAllocationCount(), 0);
}
}  // namespace

TEST(BodyWrenchJacobian, MatchesTheWholeTreeJacobianTransposeAndVirtualPower) {
    NM_REQUIRE_MODEL(g2392, kGait2392);
    checkModel(*g2392);
    NM_REQUIRE_MODEL(g10, kGait10dof);
    checkModel(*g10);
}
