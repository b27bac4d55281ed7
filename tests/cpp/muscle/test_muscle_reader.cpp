// Reading muscles from the reference models and from synthetic XML; MuscleSet.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"
#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/muscle/muscle_reader.hpp"

using namespace neuromech;
using neuromech::test::thrownMessage;

TEST(MuscleReader, Gait2392Thelen) {
    NM_REQUIRE_SPEC(spec, test::kGait2392);
    const auto muscles = readMuscles(*spec);
    ASSERT_EQ(muscles.size(), 92u);
    const MuscleSpec* m = nullptr;
    for (const auto& s : muscles)
        if (s.name == "glut_med1_r") m = &s;
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->model, MuscleModel::Thelen2003);
    EXPECT_EQ(m->maxIsometricForce, 819);
    EXPECT_EQ(m->optimalFiberLength, 0.053499999999999999);
    EXPECT_EQ(m->tendonSlackLength, 0.078);
    EXPECT_EQ(m->fMaxTendonStrain, 0.033000000000000002);
    EXPECT_EQ(m->kShapeActive, 0.5);
    EXPECT_EQ(m->kShapePassive, 4);
    EXPECT_EQ(m->af, 0.29999999999999999);
    EXPECT_EQ(m->flen, 1.8);
    EXPECT_EQ(m->activationTimeConstant, 0.01);
    // Absent from the file: OpenSim 4.6's defaults.
    EXPECT_EQ(m->fvLinearExtrapThreshold, 0.95);
    EXPECT_EQ(m->minimumActivation, 0.01);
    EXPECT_EQ(m->maximumPennationAngle, std::acos(0.1));
    EXPECT_GT(m->line, 0);
    EXPECT_GE(m->path.points.size(), 2u);
}

TEST(MuscleReader, Gait10dofMillard) {
    NM_REQUIRE_SPEC(spec, test::kGait10dof);
    const auto muscles = readMuscles(*spec);
    ASSERT_EQ(muscles.size(), 18u);
    for (const auto& s : muscles) {
        EXPECT_EQ(s.model, MuscleModel::Millard2012Equilibrium);
        EXPECT_EQ(s.activeForceLengthMinimumValue, 0.0);
        EXPECT_EQ(s.fiberDamping, 0.1);  // absent: the damped model
        EXPECT_EQ(s.minimumActivation, 0.01);
        EXPECT_EQ(s.forceVelocityEccentricSlopeNearVmax, 0.14999999999999999);
        EXPECT_EQ(s.fiberForceLengthStiffnessAtOneNormForce, 2.0 / 0.7);  // fitted values
        EXPECT_EQ(s.tendonForceLengthStiffnessAtOneNormForce, 1.375 / 0.049);
        EXPECT_EQ(s.tendonForceLengthNormForceAtToeEnd, 2.0 / 3.0);
    }
}

TEST(MuscleReader, DeGrooteUnderComponents) {
    NM_REQUIRE_SPEC(spec, "gait2d/2D_gait.osim");
    const auto muscles = readMuscles(*spec);
    ASSERT_EQ(muscles.size(), 18u);
    for (const auto& s : muscles) {
        EXPECT_EQ(s.model, MuscleModel::DeGrooteFregly2016);
        EXPECT_TRUE(s.ignoreTendonCompliance);
        EXPECT_EQ(s.fiberDamping, 0.01);
        EXPECT_EQ(s.deactivationTimeConstant, 0.060);
        EXPECT_EQ(s.activationDynamicsSmoothing, 0.1);
        EXPECT_EQ(s.defaultActivation, 0.01);
    }
}

TEST(MuscleReader, Arm26v30000MinimumActivationIsRejectedAsInOpenSim4) {
    NM_REQUIRE_SPEC(spec, "arm26/arm26.osim");
    const std::string msg = thrownMessage<std::invalid_argument>([&] { readMuscles(*spec); });
    EXPECT_CONTAINS(msg, "arm26.osim:");
    EXPECT_CONTAINS(msg, "Thelen2003Muscle 'TRIlong'");
    EXPECT_CONTAINS(msg, "minimum_activation");
    NM_REQUIRE_SPEC(spec4, "arm26/arm26_v40000.osim");
    EXPECT_EQ(readMuscles(*spec4).size(), 6u);
}

namespace {
std::string thelenXml(const std::string& extra) {
    return "<Thelen2003Muscle name=\"m1\"><GeometryPath><PathPointSet><objects>"
           "<PathPoint "
           "name=\"p1\"><socket_parent_frame>/bodyset/a</socket_parent_frame><location>0 0 "
           "0</location></PathPoint>"
           "<PathPoint "
           "name=\"p2\"><socket_parent_frame>/bodyset/b</socket_parent_frame><location>0 1 "
           "0</location></PathPoint>"
           "</objects></PathPointSet></GeometryPath>" +
           extra + "</Thelen2003Muscle>";
}
}  // namespace

TEST(MuscleReader, SyntheticXmlDefaultsAndErrors) {
    MuscleSpec s = readMuscleXml(thelenXml("<optimal_fiber_length>0.2</optimal_fiber_length>"),
                                 "x.osim:7: m1");
    EXPECT_EQ(s.optimalFiberLength, 0.2);
    EXPECT_EQ(s.maxIsometricForce, 1000);  // OpenSim's defaults
    EXPECT_EQ(s.tendonSlackLength, 0.2);
    EXPECT_EQ(s.fMaxTendonStrain, 0.04);
    EXPECT_EQ(s.flen, 1.4);
    EXPECT_EQ(s.defaultFiberLength, 0.1);
    EXPECT_EQ(s.path.points.size(), 2u);
    std::string msg = thrownMessage<std::invalid_argument>([] {
        readMuscleXml(thelenXml("<optimal_fiber_length>-0.1</optimal_fiber_length>"),
                      "x.osim:7: m1");
    });
    EXPECT_CONTAINS(msg, "x.osim:7: m1");
    EXPECT_CONTAINS(msg, "optimal_fiber_length must be > 0, found -0.1");
    msg = thrownMessage<std::invalid_argument>([] {
        readMuscleXml(thelenXml("<max_isometric_force>lots</max_isometric_force>"), "x.osim:7: m1");
    });
    EXPECT_CONTAINS(msg, "not a number");
    msg = thrownMessage<std::invalid_argument>([] {
        readMuscleXml(
            "<Millard2012EquilibriumMuscle "
            "name=\"m2\"><TendonForceLengthCurve><curviness>0.3</curviness>"
            "</TendonForceLengthCurve></Millard2012EquilibriumMuscle>",
            "y.osim:3: m2");
    });
    EXPECT_CONTAINS(msg, "all be given or all be absent");
    msg = thrownMessage<std::invalid_argument>(
        [] { readMuscleXml("<RigidTendonMuscle name=\"r\"/>", "z.osim:1: r"); });
    EXPECT_CONTAINS(msg, "unsupported muscle type");
}

TEST(MuscleSet, BatchedEquilibriumAndActivation) {
    NM_REQUIRE_SPEC(spec, test::kGait10dof);
    MuscleSet ms(*spec);
    ASSERT_EQ(ms.size(), 18);
    const int i = ms.index("soleus_r");
    EXPECT_EQ(ms.names()[i], "soleus_r");
    EXPECT_THROW(ms.index("nope"), std::out_of_range);
    const MuscleSpec& s = ms.spec(i);
    const double lMT = s.tendonSlackLength * 1.02 + s.optimalFiberLength;
    EquilibriumResult r = ms.equilibrium(i, 0.3, lMT, 0.0);
    ASSERT_EQ(r.status, EquilibriumStatus::Converged) << r.message;
    const MuscleState st = ms.state(i, 0.3, lMT, 0.0, r.fiberStateValue);
    EXPECT_EQ(st.tendonForce, r.state.tendonForce);
    Eigen::VectorXd u = Eigen::VectorXd::Constant(18, 0.6), a = Eigen::VectorXd::Constant(18, 0.2);
    const Eigen::VectorXd d = ms.activationDerivatives(u, a);
    EXPECT_NEAR(d[i], 0.4 / (s.activationTimeConstant * 0.8), 1e-12);
    EXPECT_THROW(ms.activationDerivatives(u.head(3), a), std::invalid_argument);
}
