// ClosedLoopSimulation: energy conservation of a bouncing ball (no dissipation, no friction),
// a block carried by the moving platform through friction, zero-order hold at the control
// rate, termination statuses (controller NaN, fall) and bad settings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../contact/contact_models.hpp"
#include "neuromech/io/osim_reader.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/sim/closed_loop_simulation.hpp"

using namespace neuromech;

namespace {

int column(const ClosedLoopResult& r, const std::string& name) {
    for (size_t i = 0; i < r.columns.size(); ++i)
        if (r.columns[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
}

class ConstantController : public Controller {
  public:
    explicit ConstantController(Eigen::VectorXd tau) : tau_(std::move(tau)) {}
    std::string name() const override { return "constant"; }
    void compute(const ControllerInput& in, ControllerOutput& out) override {
        out.tau = tau_;
        times.push_back(in.time);
    }
    std::vector<double> times;

  private:
    Eigen::VectorXd tau_;
};

class NaNController : public Controller {
  public:
    std::string name() const override { return "broken_balance"; }
    void compute(const ControllerInput& in, ControllerOutput& out) override {
        if (in.time >= 0.0195) out.tau[2] = std::nan("");
    }
};

// A 10 kg planar block on two spheres (friction 0.8, transition velocity vt [m/s]) on a
// platform that moves 6 cm at 40 cm/s from 0.2 s.
struct BlockOnPlatform {
    std::shared_ptr<const Model> model;
    std::shared_ptr<const ContactSet> contact;
};
BlockOnPlatform blockOnPlatform(double vt) {
    const std::string spheres = test::sphereXml("a", "body", "-0.1 -0.05 0", 0.02) +
                                test::sphereXml("b", "body", "0.1 -0.05 0", 0.02);
    const ModelSpec spec = readOsimString(
        test::planarBodyOsim(10.0, 0.05, 0.0689, spheres,
                             test::huntCrossleyXml("hc", "a b floor", 2e7, 5.0, 0.8, 0.8, 0, vt)));
    auto model = Model::build(spec);
    ContactSpec cs = readContactSpec(spec);
    cs.halfSpaces[0].onSupportSurface = true;
    auto contact = std::make_shared<const ContactSet>(
        *model, cs, SupportSurface(test::platformTranslation(0.2)));
    return {model, contact};
}

}  // namespace

TEST(ClosedLoopSimulation, BouncingBallConservesEnergy) {
    const ModelSpec spec = readOsimString(
        test::planarBodyOsim(2.0, 0.002, 0.3, test::sphereXml("ball", "body", "0 0 0", 0.05),
                             test::huntCrossleyXml("hc", "ball floor", 1e7, 0, 0, 0, 0, 0.1)));
    const auto model = Model::build(spec);
    auto contact = std::make_shared<const ContactSet>(*model, readContactSpec(spec));
    ClosedLoopSimulation sim(model, contact, nullptr);
    ClosedLoopSettings s;
    s.duration = 0.6;  // falls 0.25 m (0.226 s), bounces, comes back up
    s.controlRate = 100;
    s.integrator.accuracy = 1e-9;
    s.integrator.absoluteTolerance = 1e-11;
    Eigen::VectorXd q0 = model->defaultQ(), u0 = Eigen::VectorXd::Zero(3);
    u0[1] = 0.3;  // some horizontal speed and spin: nothing may couple without friction
    u0[0] = 2.0;
    const ClosedLoopResult r = sim.run(q0, u0, s);
    ASSERT_EQ(r.status, SimulationStatus::Completed) << r.message;
    Data d(*model);
    ContactData cd = contact->makeData();
    double e0 = 0, maxDev = 0, minY = 1;
    for (int i = 0; i < r.values.rows(); ++i) {
        const Eigen::VectorXd q = r.values.row(i).segment(1, 3).transpose();
        const Eigen::VectorXd u = r.values.row(i).segment(4, 3).transpose();
        setState(*model, d, q, u);
        computeMassMatrix(*model, d);
        contact->computeForces(*model, d, 0, cd, nullptr);
        const double e = 0.5 * u.dot(d.M * u) + 2.0 * 9.80665 * q[2] + cd.potentialEnergy;
        if (i == 0) e0 = e;
        maxDev = std::max(maxDev, std::abs(e - e0));
        minY = std::min(minY, q[2]);
    }
    EXPECT_LT(minY, 0.05);                             // it did hit the ground
    EXPECT_GT(r.values(r.values.rows() - 1, 3), 0.2);  // and bounced back up
    EXPECT_LT(maxDev / e0, 1e-6) << "energy drift " << maxDev << " J of " << e0;
    // Without friction the horizontal speed and spin are untouched.
    EXPECT_NEAR(r.finalU[1], 0.3, 1e-9);
    EXPECT_NEAR(r.finalU[0], 2.0, 1e-9);
}

TEST(ClosedLoopSimulation, BlockRidesTheMovingPlatform) {
    // A 10 kg block on two spheres (planar), friction 0.8, the platform moves 6 cm at 40 cm/s.
    const auto [model, contact] = blockOnPlatform(0.01);
    ClosedLoopSimulation sim(model, contact, nullptr);
    ClosedLoopSettings s;
    s.duration = 0.8;
    s.controlRate = 200;
    const ClosedLoopResult r = sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s);
    ASSERT_EQ(r.status, SimulationStatus::Completed) << r.message;
    const int tx = column(r, "tx"), vx = column(r, "tx_u"), px = column(r, "surface_position_x");
    const double x0 = r.values(static_cast<int>(0.2 * 200), tx);
    for (int i = 0; i < r.values.rows(); ++i) {
        const double t = r.values(i, 0);
        EXPECT_NEAR(r.values(i, tx) - x0, r.values(i, px), 2e-3) << "t = " << t;
        if (t > 0.33 && t < 0.34) EXPECT_NEAR(r.values(i, vx), 0.4, 0.02) << "cruise at t = " << t;
    }
    EXPECT_NEAR(r.values(r.values.rows() - 1, px), 0.06, 1e-15);
    EXPECT_NEAR(r.finalQ[1] - x0, 0.06, 2e-3);
    EXPECT_NEAR(r.finalU[1], 0.0, 0.01);
}

TEST(ClosedLoopSimulation, ZeroOrderHoldAtTheControlRate) {
    const ModelSpec spec = readOsimString(test::planarBodyOsim(1.0, 0.01, 0.3, "", ""));
    const auto model = Model::build(spec);
    Eigen::VectorXd tau(3);
    tau << 0.0, 0.5, 1.0 * 9.80665;  // weight cancelled, 0.5 N along x
    auto ctrl = std::make_shared<ConstantController>(tau);
    ClosedLoopSimulation sim(model, nullptr, ctrl);
    ClosedLoopSettings s;
    s.duration = 0.1;
    s.controlRate = 250;
    const ClosedLoopResult r = sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s);
    ASSERT_EQ(r.status, SimulationStatus::Completed);
    ASSERT_EQ(ctrl->times.size(), 26u);  // t = 0, 4 ms, ..., 100 ms
    EXPECT_NEAR(ctrl->times[3], 0.012, 1e-15);
    EXPECT_NEAR(r.finalQ[1], 0.5 * 0.5 * 0.01, 1e-12);  // x = a t^2 / 2
    EXPECT_NEAR(r.finalQ[2], 0.3, 1e-12);
    EXPECT_EQ(r.values.rows(), 26);
    EXPECT_EQ(r.values(5, column(r, "tx_tau")), 0.5);
}

TEST(ClosedLoopSimulation, ControllerNaNStopsWithItsName) {
    const ModelSpec spec = readOsimString(test::planarBodyOsim(1.0, 0.01, 0.3, "", ""));
    const auto model = Model::build(spec);
    ClosedLoopSimulation sim(model, nullptr, std::make_shared<NaNController>());
    ClosedLoopSettings s;
    s.duration = 1.0;
    s.controlRate = 1000;
    const ClosedLoopResult r = sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s);
    EXPECT_EQ(r.status, SimulationStatus::ControllerFailed);
    EXPECT_NE(r.message.find("broken_balance"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("'ty'"), std::string::npos) << r.message;
    EXPECT_NEAR(r.endTime, 0.02, 1e-12);
    EXPECT_EQ(r.values.rows(), 20);  // t = 0 ... 19 ms kept
    EXPECT_NEAR(r.values(19, 0), 0.019, 1e-15);
    // Free fall so far: y = 0.3 - g t^2 / 2.
    EXPECT_NEAR(r.finalQ[2], 0.3 - 0.5 * 9.80665 * 0.02 * 0.02, 1e-10);
}

TEST(ClosedLoopSimulation, FallAndBadSettings) {
    const ModelSpec spec = readOsimString(test::planarBodyOsim(1.0, 0.01, 0.3, "", ""));
    const auto model = Model::build(spec);
    ClosedLoopSimulation sim(model, nullptr, nullptr);
    ClosedLoopSettings s;
    s.duration = 1.0;
    s.fallBody = "body";
    s.fallHeight = 0.1;
    const ClosedLoopResult r = sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s);
    EXPECT_EQ(r.status, SimulationStatus::Fell);
    const double tFall = std::sqrt(2 * 0.2 / 9.80665);  // 0.2019 s
    EXPECT_GT(r.endTime, tFall);
    EXPECT_LT(r.endTime, tFall + 0.0011);
    EXPECT_NE(r.message.find("body 'body' fell"), std::string::npos) << r.message;
    s.controlRate = 0;
    EXPECT_THROW(sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s), std::invalid_argument);
    s.controlRate = -5;
    try {
        sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s);
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("control rate must be > 0"), std::string::npos);
    }
}

TEST(ClosedLoopSimulation, FallWhenTheSupportContactCarriesNoLoad) {
    // The block on the platform: standing, its group "body" carries the weight (no fall); lifted
    // by an upward push of 2 m g from 0.3 s, it leaves the ground and the run ends 50 ms after
    // the last loaded tick.
    const auto [model, contact] = blockOnPlatform(0.01);
    ClosedLoopSimulation sim(model, contact, nullptr);
    ClosedLoopSettings s;
    s.duration = 0.5;
    s.controlRate = 1000;
    s.fallContactGroup = "body";
    const ClosedLoopResult still = sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s);
    EXPECT_EQ(still.status, SimulationStatus::Completed) << still.message;
    Eigen::VectorXd push = Eigen::VectorXd::Zero(3);
    push[2] = 2.0 * 10.0 * 9.80665;  // ty
    struct Lift : Controller {
        Eigen::VectorXd tau;
        std::string name() const override { return "lift"; }
        void compute(const ControllerInput& in, ControllerOutput& out) override {
            if (in.time >= 0.3) out.tau = tau;
        }
    };
    auto lift = std::make_shared<Lift>();
    lift->tau = push;
    ClosedLoopSimulation lifted(model, contact, lift);
    const ClosedLoopResult r = lifted.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s);
    EXPECT_EQ(r.status, SimulationStatus::Fell);
    EXPECT_NE(r.message.find("contact group 'body' has carried no load since t = "),
              std::string::npos)
        << r.message;
    // The unloaded time in whole ticks: "(0.05 s at t = ...", not 0.0499999999999998.
    EXPECT_NE(r.message.find(" s (0.05 s at t = "), std::string::npos) << r.message;
    EXPECT_GT(r.endTime, 0.35);
    EXPECT_LT(r.endTime, 0.40);
    // Bad settings name the groups.
    s.fallContactGroup = "foot_r";
    try {
        sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s);
        FAIL() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(
            std::string(e.what()).find("'foot_r' is not a contact group; the groups are 'body'"),
            std::string::npos)
            << e.what();
    }
    s.fallContactGroup = "body";
    s.fallContactTime = 0.0;
    EXPECT_THROW(sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s), std::invalid_argument);
}

TEST(ClosedLoopSimulation, SpringDamperToAPointIsADampedOscillator) {
    const ModelSpec spec = readOsimString(test::planarBodyOsim(2.0, 0.01, 0.3, "", ""));
    const auto model = Model::build(spec);
    const double m = 2.0, k = 200.0, c = 4.0, g = 9.80665;
    ClosedLoopSimulation sim(model, nullptr, nullptr);
    sim.addLoad(std::make_shared<PointTrackingSpringDamper>(
        *model, "hold", "body", Eigen::Vector3d::Zero(), k, c, Eigen::VectorXd::Zero(1),
        Eigen::RowVector3d(0.0, 0.3, 0.0)));
    ClosedLoopSettings s;
    s.duration = 1.0;
    s.controlRate = 100;
    s.integrator.accuracy = 1e-11;
    s.integrator.absoluteTolerance = 1e-13;
    const ClosedLoopResult r = sim.run(model->defaultQ(), Eigen::VectorXd::Zero(3), s);
    ASSERT_EQ(r.status, SimulationStatus::Completed) << r.message;
    // z = y - y_eq: z'' + (c/m) z' + (k/m) z = 0 from z(0) = m g / k, z'(0) = 0.
    const double w0 = std::sqrt(k / m), zeta = c / (2 * m * w0),
                 wd = w0 * std::sqrt(1 - zeta * zeta);
    const double z0 = m * g / k, yeq = 0.3 - z0;
    for (int i = 0; i < r.values.rows(); ++i) {
        const double t = r.values(i, 0);
        const double z =
            z0 * std::exp(-zeta * w0 * t) * (std::cos(wd * t) + zeta * w0 / wd * std::sin(wd * t));
        EXPECT_NEAR(r.values(i, 3), yeq + z, 1e-8) << t;
    }
    EXPECT_THROW(PointTrackingSpringDamper(*model, "bad", "femur", Eigen::Vector3d::Zero(), k, c,
                                           Eigen::VectorXd::Zero(1), Eigen::RowVector3d(0, 0, 0)),
                 std::invalid_argument);
    EXPECT_THROW(PointTrackingSpringDamper(*model, "bad", "body", Eigen::Vector3d::Zero(), -1, c,
                                           Eigen::VectorXd::Zero(1), Eigen::RowVector3d(0, 0, 0)),
                 std::invalid_argument);
}

TEST(ClosedLoopSimulation, Rosenbrock2MatchesDormandPrinceOnStiffFrictionWithFarFewerSteps) {
    // The block of BlockRidesTheMovingPlatform with a 0.1 mm/s friction transition velocity
    // (stick friction mu N / v_t = 8e5 N s/m on 10 kg, as stiff as a loaded foot's: the explicit
    // step is stability-limited to ~40 us): the linearly implicit ROS2 at a loose tolerance
    // follows the tight Dormand-Prince run.
    const auto [model, contact] = blockOnPlatform(1e-4);
    ClosedLoopSimulation sim(model, contact, nullptr);
    ClosedLoopSettings s;
    s.duration = 0.8;
    s.controlRate = 200;
    s.integrator.accuracy = 1e-8;
    s.integrator.absoluteTolerance = 1e-10;
    const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(3);
    const ClosedLoopResult ref = sim.run(model->defaultQ(), u0, s);
    s.method = IntegrationMethod::Rosenbrock2;
    s.integrator.accuracy = 1e-3;
    s.integrator.absoluteTolerance = 1e-3;
    const ClosedLoopResult r = sim.run(model->defaultQ(), u0, s);
    ASSERT_EQ(ref.status, SimulationStatus::Completed) << ref.message;
    ASSERT_EQ(r.status, SimulationStatus::Completed) << r.message;
    ASSERT_EQ(r.values.rows(), ref.values.rows());
    const int tx = column(r, "tx"), ty = column(r, "ty"), vx = column(r, "tx_u");
    double dx = 0, dv = 0;
    for (int i = 0; i < r.values.rows(); ++i) {
        dx = std::max({dx, std::abs(r.values(i, tx) - ref.values(i, tx)),
                       std::abs(r.values(i, ty) - ref.values(i, ty))});
        dv = std::max(dv, std::abs(r.values(i, vx) - ref.values(i, vx)));
    }
    EXPECT_LT(dx, 1e-4) << "position [m]";
    EXPECT_LT(dv, 5e-3) << "speed [m/s]";
    EXPECT_LT(10 * r.evaluations, ref.evaluations)
        << "ROS2 " << r.evaluations << " evaluations, DP45 " << ref.evaluations;
    EXPECT_STREQ(integrationMethodName(s.method), "rosenbrock2");
}

TEST(ClosedLoopSimulation, Rosenbrock2TreatsStiffJointLimitsImplicitly) {
    // A pendulum released 30 deg from the vertical swings onto a CoordinateLimitForce at -20 deg
    // and creeps into it: its damping (2000 N m s/rad on 0.33 kg m^2, a decay rate of 6e3 1/s)
    // limits an explicit step to a fraction of a millisecond. ROS2 with the limit's Jacobian in
    // its linear system follows a tight Dormand-Prince run; at the same loose tolerance
    // Dormand-Prince needs many times its evaluations (measured while writing this test: without
    // the limit's Jacobian ROS2 took 2655 evaluations, with it 756).
    const std::string xml = R"(<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="limited_pendulum">
  <gravity>0 -9.81 0</gravity><Ground name="ground"/>
  <BodySet><objects><Body name="link"><mass>1</mass><mass_center>0 -0.5 0</mass_center>
    <inertia>0.08 0.01 0.08 0 0 0</inertia></Body></objects></BodySet>
  <JointSet><objects><PinJoint name="hinge"><socket_parent_frame>/ground</socket_parent_frame>
    <socket_child_frame>/bodyset/link</socket_child_frame>
    <coordinates><Coordinate name="theta"><default_value>-0.5236</default_value></Coordinate>
    </coordinates></PinJoint></objects></JointSet>
  <ForceSet><objects><CoordinateLimitForce name="stop"><coordinate>theta</coordinate>
    <upper_stiffness>5</upper_stiffness><upper_limit>-20</upper_limit>
    <lower_stiffness>5</lower_stiffness><lower_limit>-90</lower_limit>
    <damping>34.9</damping><transition>0.1</transition></CoordinateLimitForce></objects></ForceSet>
</Model></OpenSimDocument>)";
    auto model = Model::build(readOsimString(xml, "limited_pendulum.osim"));
    ASSERT_NEAR(model->coordinateForces().limits[0].damping, 34.9 * 180 / M_PI, 1e-9);
    ClosedLoopSimulation sim(model, nullptr, nullptr);
    ClosedLoopSettings s;
    s.duration = 0.6;
    s.controlRate = 100;
    s.integrator.accuracy = 1e-8;
    s.integrator.absoluteTolerance = 1e-10;
    const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(1);
    const ClosedLoopResult ref = sim.run(model->defaultQ(), u0, s);
    s.integrator.accuracy = 1e-4;
    s.integrator.absoluteTolerance = 1e-4;
    const ClosedLoopResult loose = sim.run(model->defaultQ(), u0, s);
    s.method = IntegrationMethod::Rosenbrock2;
    const ClosedLoopResult r = sim.run(model->defaultQ(), u0, s);
    for (const ClosedLoopResult* x : {&ref, &loose, &r})
        ASSERT_EQ(x->status, SimulationStatus::Completed) << x->message;
    const int th = column(r, "theta");
    double dq = 0, qmax = -1;
    for (int i = 0; i < r.values.rows(); ++i) {
        dq = std::max(dq, std::abs(r.values(i, th) - ref.values(i, th)));
        qmax = std::max(qmax, ref.values(i, th));
    }
    // It reached the limit and was held within a degree of it.
    EXPECT_GT(qmax, -20.0 * M_PI / 180);
    EXPECT_LT(qmax, -19.0 * M_PI / 180);
    EXPECT_LT(dq, 1e-3) << "theta [rad]";
    std::printf(
        "stiff limit: ROS2 %ld evaluations, DP45 at 1e-4 %ld, at 1e-8 %ld; theta %.2g rad\n",
        r.evaluations, loose.evaluations, ref.evaluations, dq);
    EXPECT_LT(3 * r.evaluations, loose.evaluations)
        << "ROS2 " << r.evaluations << " evaluations, DP45 at the same tolerance "
        << loose.evaluations;
}
