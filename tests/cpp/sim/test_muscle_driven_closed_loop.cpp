// MuscleDrivenClosedLoop: held excitations and torques give the open-loop forward simulation
// of the same ODE (simulateForward), a locked coordinate stays put while the others follow the
// model with that joint welded, a non-finite excitation ends the run naming the muscle, and the
// columns carry the excitations, activations and fiber lengths.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"
#include "neuromech/sim/forward_simulation.hpp"
#include "neuromech/sim/muscle_driven_closed_loop.hpp"

using namespace neuromech;

namespace {
const char* kArm26 = "arm26/arm26_v40000.osim";

int column(const ClosedLoopResult& r, const std::string& name) {
    for (size_t i = 0; i < r.columns.size(); ++i)
        if (r.columns[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
}

// Excitations e (NaN on muscle `bad` from t >= tBad) and torques tau, constant.
class HeldController : public Controller {
  public:
    HeldController(Eigen::VectorXd e, Eigen::VectorXd tau, int bad = -1, double tBad = 0)
        : e_(std::move(e)), tau_(std::move(tau)), bad_(bad), tBad_(tBad) {}
    std::string name() const override { return "held"; }
    void compute(const ControllerInput& in, ControllerOutput& out) override {
        out.excitations = e_;
        out.tau = tau_;
        if (bad_ >= 0 && in.time >= tBad_) out.excitations[bad_] = std::nan("");
    }

  private:
    Eigen::VectorXd e_, tau_;
    int bad_;
    double tBad_;
};

ClosedLoopSettings settings(double duration) {
    ClosedLoopSettings s;
    s.duration = duration;
    s.controlRate = 100;
    s.integrator.accuracy = 1e-9;
    s.integrator.absoluteTolerance = 1e-11;
    return s;
}
}  // namespace

TEST(MuscleDrivenClosedLoop, HeldControlsMatchTheOpenLoopForwardSimulation) {
    NM_REQUIRE_MODEL(model, kArm26);
    auto md = std::make_shared<const MuscleDrivenModel>(model);
    Eigen::VectorXd e(6);
    e << 0.6, 0.1, 0.3, 0.05, 0.4, 0.2;
    Eigen::VectorXd tau(2);
    tau << 1.5, -0.5;
    MuscleDrivenClosedLoop sim(md, nullptr, std::make_shared<HeldController>(e, tau));
    ASSERT_EQ(sim.stateSize(), 16);
    const Eigen::VectorXd q0 = model->defaultQ(), u0 = Eigen::VectorXd::Zero(2);
    const Eigen::VectorXd x0 = sim.initialState(q0, u0, e);
    const ClosedLoopResult r = sim.runFrom(x0, settings(0.3));
    ASSERT_EQ(r.status, SimulationStatus::Completed) << r.message;
    ASSERT_EQ(r.values.rows(), 31);
    EXPECT_EQ(r.columns[column(r, "TRIlong.excitation")], "TRIlong.excitation");
    EXPECT_EQ(r.values(5, column(r, "BIClong.excitation")), e[3]);

    // The same ODE through simulateForward (one integration, no restarts at the ticks).
    const AppliedForceFunction torques = [&](double, const Model&, const Data&,
                                             Eigen::Ref<Eigen::VectorXd> g,
                                             BodyForces&) { g += tau; };
    IntegratorSettings is = settings(0.3).integrator;
    const ForwardResult f = simulateForward(
        *md, [&](double, Eigen::Ref<Eigen::VectorXd> out) { out = e; }, 0.0, x0,
        uniformReportTimes(0.0, 0.3, 0.01), is, &torques);
    ASSERT_EQ(f.states.numRows(), 31);
    const std::vector<std::string>& legacy = md->legacyStateNames();
    double worst = 0;
    for (int k = 0; k < 31; ++k)
        for (int j = 0; j < md->numStates(); ++j) {
            const double scale = j < 4 ? 1.0 : std::abs(x0[j]) + 1e-3;
            worst = std::max(
                worst, std::abs(r.values(k, column(r, legacy[j])) - f.states.data(k, j)) / scale);
        }
    EXPECT_LT(worst, 1e-5);  // integrator error: one run restarts at every tick
    // It moved: the elbow flexed under the biceps and the torque.
    EXPECT_GT(std::abs(r.finalQ[1] - q0[1]), 0.05);
    EXPECT_EQ(r.finalState.size(), 16);
}

TEST(MuscleDrivenClosedLoop, LockedCoordinateStaysWhileTheRestFollowsTheWeldedModel) {
    NM_REQUIRE_SPEC(spec, kArm26);
    ModelSpec flagged = *spec;
    flagged.joints[1].coordinates[0].locked = true;  // r_shoulder_elev
    flagged.joints[1].coordinates[0].defaultValue = 0.4;
    ModelSpec welded = lockCoordinates(*spec, {"r_shoulder_elev"}, {0.4});
    auto ma = std::make_shared<const MuscleDrivenModel>(Model::build(flagged));
    auto mb = std::make_shared<const MuscleDrivenModel>(Model::build(welded));
    ASSERT_EQ(ma->lockedCoordinates(), std::vector<int>{0});
    const Eigen::VectorXd e = Eigen::VectorXd::Constant(6, 0.3);
    MuscleDrivenClosedLoop a(ma, nullptr,
                             std::make_shared<HeldController>(e, Eigen::VectorXd::Zero(2)));
    MuscleDrivenClosedLoop b(mb, nullptr,
                             std::make_shared<HeldController>(e, Eigen::VectorXd::Zero(1)));
    Eigen::VectorXd qa = ma->model().defaultQ(), ua(2);
    ua << 2.0, 0.0;  // a speed on the locked coordinate is dropped
    const ClosedLoopResult ra = a.run(qa, ua, settings(0.2));
    const ClosedLoopResult rb =
        b.run(mb->model().defaultQ(), Eigen::VectorXd::Zero(1), settings(0.2));
    ASSERT_EQ(ra.status, SimulationStatus::Completed) << ra.message;
    ASSERT_EQ(rb.status, SimulationStatus::Completed) << rb.message;
    ASSERT_EQ(ra.values.rows(), rb.values.rows());
    for (int k = 0; k < ra.values.rows(); ++k) {
        EXPECT_EQ(ra.values(k, column(ra, "r_shoulder_elev")), 0.4);
        EXPECT_EQ(ra.values(k, column(ra, "r_shoulder_elev_u")), 0.0);
        EXPECT_NEAR(ra.values(k, column(ra, "r_elbow_flex")),
                    rb.values(k, column(rb, "r_elbow_flex")), 1e-6);
        EXPECT_NEAR(ra.values(k, column(ra, "BIClong.fiber_length")),
                    rb.values(k, column(rb, "BIClong.fiber_length")), 1e-8);
    }
    EXPECT_GT(std::abs(ra.finalQ[1] - qa[1]), 0.05);
    // ROS2 keeps the locked coordinate exactly still too (identity rows of its linear system)
    // and follows the same motion.
    ClosedLoopSettings s2 = settings(0.2);
    s2.method = IntegrationMethod::Rosenbrock2;
    s2.integrator.accuracy = 1e-6;
    s2.integrator.absoluteTolerance = 1e-8;
    const ClosedLoopResult r2 = a.run(qa, ua, s2);
    ASSERT_EQ(r2.status, SimulationStatus::Completed) << r2.message;
    ASSERT_EQ(r2.values.rows(), rb.values.rows());
    double de = 0.0;
    for (int k = 0; k < r2.values.rows(); ++k) {
        EXPECT_EQ(r2.values(k, column(r2, "r_shoulder_elev")), 0.4);
        EXPECT_EQ(r2.values(k, column(r2, "r_shoulder_elev_u")), 0.0);
        de = std::max(de, std::abs(r2.values(k, column(r2, "r_elbow_flex")) -
                                   rb.values(k, column(rb, "r_elbow_flex"))));
    }
    EXPECT_LT(de, 1e-4);
}

TEST(MuscleDrivenClosedLoop, NonFiniteExcitationEndsTheRunNamingTheMuscle) {
    NM_REQUIRE_MODEL(model, kArm26);
    auto md = std::make_shared<const MuscleDrivenModel>(model);
    MuscleDrivenClosedLoop sim(md, nullptr,
                               std::make_shared<HeldController>(Eigen::VectorXd::Constant(6, 0.2),
                                                                Eigen::VectorXd::Zero(2), 4, 0.05));
    const ClosedLoopResult r = sim.run(model->defaultQ(), Eigen::VectorXd::Zero(2), settings(0.2));
    EXPECT_EQ(r.status, SimulationStatus::ControllerFailed);
    EXPECT_CONTAINS(r.message, "'BICshort.excitation'");
    EXPECT_NEAR(r.endTime, 0.05, 1e-12);
    EXPECT_EQ(r.values.rows(), 5);  // t = 0 .. 0.04 kept
    EXPECT_CONTAINS(test::thrownMessage<std::invalid_argument>([&] {
                        sim.initialState(model->defaultQ(), Eigen::VectorXd::Zero(2),
                                         Eigen::VectorXd::Constant(6, 1.5));
                    }),
                    "expected in [0, 1]");
    EXPECT_CONTAINS(test::thrownMessage<std::invalid_argument>(
                        [&] { sim.runFrom(Eigen::VectorXd::Zero(4), settings(0.1)); }),
                    "y0 has size 4");
}
