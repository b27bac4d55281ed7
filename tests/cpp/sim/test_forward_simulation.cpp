// Open-loop forward simulation: arm26 driven by OpenSim's static-optimization controls against
// OpenSim's ForwardTool reference, initial states from .sto files, controls resolved against
// the muscles, and errors (missing actuator, missing column, bad final time, blow-up).
#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"
#include "neuromech/io/storage.hpp"
#include "neuromech/sim/forward_simulation.hpp"

using namespace neuromech;

namespace {
const char* kArm26 = "arm26/arm26_v40000.osim";

#define NM_REQUIRE_FILE(var, relative)                                                \
    const std::string var = ::neuromech::test::opensimFile(relative);                 \
    if (!::neuromech::test::fileExists(var)) {                                        \
        if (::neuromech::test::runningInCI()) FAIL() << "missing " << var << " [CI]"; \
        GTEST_SKIP() << "missing " << var;                                            \
    }
}  // namespace

TEST(ForwardSimulation, Arm26DrivenByStaticOptimizationControlsConverges) {
    // arm26 for 1 s from arm26_InitialStates.sto driven by arm26_StaticOptimization_controls.xml
    // (the inputs of OpenSim's ForwardTool test). OpenSim's stored result of that run,
    // reference_arm26_Forward_states.sto, comes from Thelen2003Muscle_Deprecated (testForward.cpp
    // renames the type), not from today's Thelen2003Muscle; tests/python/test_forward_opensim.py
    // compares with OpenSim 4.6's ForwardTool on the same inputs. Here: the trajectory converges
    // with the integrator accuracy, the arm moves, and the controls and 3.x-named initial states
    // are read as they should be.
    NM_REQUIRE_MODEL(model, kArm26);
    NM_REQUIRE_FILE(controlsFile, "arm26/arm26_StaticOptimization_controls.xml");
    NM_REQUIRE_FILE(initialFile, "arm26/arm26_InitialStates.sto");
    MuscleDrivenModel m(model);
    const ControlSetExcitations controls(m, readControls(controlsFile));
    EXPECT_TRUE(controls.uncontrolledMuscles().empty());
    const Eigen::VectorXd x0 = initialStateFromTable(m, readStorage(initialFile), 0.0);
    EXPECT_DOUBLE_EQ(x0[m.fiberStateIndex(0)], 0.134);  // TRIlong.fiber_length (3.x name)
    EXPECT_DOUBLE_EQ(x0[m.activationIndex(3)], 0.01);   // BIClong.activation
    const std::vector<double> times = uniformReportTimes(0.0, 1.0, 0.01);
    auto run = [&](double accuracy) {
        IntegratorSettings s;
        s.accuracy = accuracy;
        s.absoluteTolerance = 1e-3 * accuracy;
        return simulateForward(m, controls.function(), 0.0, x0, times, s);
    };
    const ForwardResult loose = run(1e-5), tight = run(1e-9);
    ASSERT_EQ(tight.states.numRows(), 101);
    EXPECT_EQ(tight.states.time[100], 1.0);
    for (int k = 0; k < m.nq(); ++k) {
        const double rms =
            std::sqrt((loose.states.data.col(k) - tight.states.data.col(k)).squaredNorm() / 101.0);
        std::printf("arm26 1 s, %s: RMS(accuracy 1e-5 vs 1e-9) = %.2g rad, final %.6f rad\n",
                    m.legacyStateNames()[k].c_str(), rms, tight.states.data(100, k));
        EXPECT_LT(rms, 1e-4);
    }
    EXPECT_GT(std::abs(tight.states.data(100, 1)), 0.1);  // the elbow moved
    EXPECT_GT(tight.stats.accepted, 10);
}

TEST(ForwardSimulation, InitialStatesByFourXNamesTailsAndDefaults) {
    NM_REQUIRE_MODEL(model, kArm26);
    MuscleDrivenModel m(model);
    TimeSeriesTable t;
    t.sourceFile = "states.sto";
    t.inDegrees = 1;
    t.metadata["inDegrees"] = "yes";
    t.labels = {"/jointset/r_shoulder/r_shoulder_elev/value", "r_elbow/r_elbow_flex/value",
                "r_elbow_flex_u", "/forceset/BRA/activation"};
    t.time = Eigen::Vector2d(0.0, 0.5);
    t.data.resize(2, 4);
    t.data << 10, 20, 30, 0.2, 11, 21, 31, 0.3;
    std::vector<std::string> defaulted;
    const Eigen::VectorXd x = initialStateFromTable(m, t, 0.7, true, &defaulted);  // row t = 0.5
    EXPECT_NEAR(x[0], 11 * M_PI / 180, 1e-15);
    EXPECT_NEAR(x[1], 21 * M_PI / 180, 1e-15);
    EXPECT_NEAR(x[3], 31 * M_PI / 180, 1e-15);
    EXPECT_EQ(x[m.activationIndex(5)], 0.3);
    EXPECT_EQ(defaulted.size(), static_cast<size_t>(m.numStates() - 4));
    EXPECT_EQ(x[m.fiberStateIndex(0)], m.defaultState()[m.fiberStateIndex(0)]);
    // Missing columns are an error unless allowed.
    EXPECT_CONTAINS(
        test::thrownMessage<std::invalid_argument>([&] { initialStateFromTable(m, t, 0.7); }),
        "states.sto: no column for state(s) /jointset/r_shoulder/r_shoulder_elev/speed");
    EXPECT_CONTAINS(test::thrownMessage<std::invalid_argument>(
                        [&] { initialStateFromTable(m, t, -1.0, true); }),
                    "no row at or before the initial time -1 s");
}

TEST(ForwardSimulation, ControlsNamingAMissingActuatorAreRejected) {
    NM_REQUIRE_MODEL(model, kArm26);
    MuscleDrivenModel m(model);
    ControlSetSpec cs = readControlsString(
        "<ControlSet><objects>\n<ControlLinear "
        "name=\"BRA.excitation\"><x_nodes><ControlLinearNode><t>0</t>"
        "<value>0.3</value></ControlLinearNode></x_nodes></ControlLinear>\n<ControlLinear "
        "name=\"DELT1.excitation\">"
        "<x_nodes><ControlLinearNode><t>0</t><value>0.3</value></ControlLinearNode></x_nodes></"
        "ControlLinear>"
        "</objects></ControlSet>",
        "c.xml");
    EXPECT_CONTAINS(
        test::thrownMessage<std::invalid_argument>([&] { ControlSetExcitations c(m, cs); }),
        "c.xml:3: control 'DELT1.excitation': model 'arm26' has no actuator named 'DELT1'");
    cs.controls.pop_back();
    const ControlSetExcitations c(m, cs);
    EXPECT_EQ(c.uncontrolledMuscles().size(), 5u);
    Eigen::VectorXd e(6);
    c.evaluate(0.2, e);
    EXPECT_EQ(e, (Eigen::VectorXd(6) << 0, 0, 0, 0, 0, 0.3).finished());
}

TEST(ForwardSimulation, BadTimesAndBlowUpAreClearErrors) {
    NM_REQUIRE_MODEL(model, kArm26);
    MuscleDrivenModel m(model);
    EXPECT_CONTAINS(
        test::thrownMessage<std::invalid_argument>([] { uniformReportTimes(0.0, 0.0, 0.01); }),
        "final time must be after the initial time 0 s, got 0 s");
    EXPECT_CONTAINS(
        test::thrownMessage<std::invalid_argument>([] { uniformReportTimes(0.0, -1.0, 0.01); }),
        "got -1 s");
    const std::vector<double> t = uniformReportTimes(0.0, 0.105, 0.01);
    ASSERT_EQ(t.size(), 12u);
    EXPECT_EQ(t.back(), 0.105);
    // A runaway generalized force makes the elbow speed blow up: the error names it.
    AppliedForceFunction runaway = [](double, const Model&, const Data&,
                                      Eigen::Ref<Eigen::VectorXd> tau,
                                      BodyForces&) { tau[1] += 1e7; };
    IntegratorSettings s;
    s.blowupThreshold = 1e4;
    const ExcitationFunction none = [](double, Eigen::Ref<Eigen::VectorXd> e) {
        e.setConstant(0.05);
    };
    try {
        simulateForward(m, none, 0.0, m.defaultState(), {0.5}, s, &runaway);
        FAIL() << "no SimulationError";
    } catch (const SimulationError& e) {
        EXPECT_EQ(e.quantity(), "/jointset/r_elbow/r_elbow_flex/speed") << e.what();
        EXPECT_GT(e.time(), 0.0);
        EXPECT_LT(e.time(), 0.5);
    }
}
