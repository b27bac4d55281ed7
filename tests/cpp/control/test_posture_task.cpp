// Tests of PostureTask (control/posture_task.cpp): finite differences and bad input.
#include "control_fixtures.hpp"
#include "neuromech/control/posture_task.hpp"

using namespace neuromech;
using namespace neuromech::test;

TEST(PostureTask, MatchesFiniteDifferencesAndRejectsBadIndices) {
    NM_REQUIRE_BALANCE_MODEL(red);
    std::mt19937 rng(24);
    PostureTask task(
        *red, {red->coordinateIndex("knee_angle_r"), red->coordinateIndex("lumbar_extension")});
    EXPECT_EQ(task.dim(), 2);
    expectTaskMatchesFiniteDifferences(*red, task, rng);
    EXPECT_THROW(PostureTask(*red, {red->nq()}), std::out_of_range);
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>([&] { PostureTask(*red, {3, 3}); }),
                    "listed twice");
}
