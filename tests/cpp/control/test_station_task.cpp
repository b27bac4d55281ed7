// Tests of StationTask (control/station_task.cpp) against finite differences on gait2392.
#include "control_fixtures.hpp"
#include "neuromech/control/station_task.hpp"

using namespace neuromech;
using namespace neuromech::test;

TEST(StationTask, MatchesFiniteDifferencesOnGait2392) {
    NM_REQUIRE_MODEL(full, kGait2392);
    NM_REQUIRE_BALANCE_MODEL(red);
    std::mt19937 rng(22);
    for (const ModelPtr& m : {full, red}) {
        const int b = m->bodyIndex("calcn_l");
        StationTask task(*m, b, m->bodyMassCenter(b));
        EXPECT_EQ(task.name(), "calcn_l");
        expectTaskMatchesFiniteDifferences(*m, task, rng);
    }
    EXPECT_THROW(StationTask(*full, full->numBodies(), Eigen::Vector3d::Zero()), std::out_of_range);
}
