// Tests of ComTask (control/com_task.cpp): x, xdot, J, Jdot u against finite differences and the
// multibody kernel's mass center on gait2392 (23 and 19 DoF).
#include "control_fixtures.hpp"
#include "neuromech/control/com_task.hpp"

using namespace neuromech;
using namespace neuromech::test;

TEST(ComTask, MatchesFiniteDifferencesOnGait2392) {
    NM_REQUIRE_MODEL(full, kGait2392);
    NM_REQUIRE_BALANCE_MODEL(red);
    std::mt19937 rng(21);
    for (const ModelPtr& m : {full, red}) {
        ComTask task(*m);
        EXPECT_EQ(task.dim(), 3);
        expectTaskMatchesFiniteDifferences(*m, task, rng);
        Data d(*m);
        const Eigen::VectorXd q = randomPose(*m, rng);
        setState(*m, d, q, Eigen::VectorXd::Zero(m->nu()));
        task.update(*m, d);
        computeCenterOfMass(*m, d);
        EXPECT_LT((task.position() - d.com).norm(), 1e-14);
    }
}

TEST(ComTask, NeedsVelocities) {
    NM_REQUIRE_MODEL(full, kGait2392);
    ComTask task(*full);
    Data d(*full);
    setPosition(*full, d, full->defaultQ());
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>([&] { task.update(*full, d); }),
                    "task 'com' needs velocities");
}
