// Tests of OrientationTask (control/orientation_task.cpp): angular velocity and Jdot u against
// finite differences of the body rotation, and orientationError, on gait2392.
#include "control_fixtures.hpp"
#include "neuromech/control/orientation_task.hpp"

using namespace neuromech;
using namespace neuromech::test;

TEST(OrientationTask, MatchesFiniteDifferencesOnGait2392) {
    NM_REQUIRE_MODEL(full, kGait2392);
    NM_REQUIRE_BALANCE_MODEL(red);
    std::mt19937 rng(23);
    for (const ModelPtr& m : {full, red}) {
        OrientationTask task(*m, m->bodyIndex("torso"));
        expectTaskMatchesFiniteDifferences(*m, task, rng, true);
        // x is the rotation vector of R_GB.
        const Eigen::AngleAxisd aa(Eigen::Vector3d(task.position()).norm(),
                                   Eigen::Vector3d(task.position()).normalized());
        EXPECT_LT((aa.toRotationMatrix() - task.rotation()).cwiseAbs().maxCoeff(), 1e-12);
    }
}

TEST(OrientationTask, ErrorIsTheRotationVectorToTheTarget) {
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const Eigen::Vector3d e(0.1, -0.2, 0.05);
    const Eigen::Matrix3d Rd = Eigen::AngleAxisd(e.norm(), e.normalized()) * R;
    EXPECT_LT((orientationError(Rd, R) - e).norm(), 1e-14);
}
