// Tests of coordinate_forces.hpp: OpenSim's CoordinateLimitForce and SpringGeneralizedForce
// against their closed forms (outside, inside and across the transition), the file's units, the
// reader's errors, and their place in inverse and forward dynamics and lockCoordinates. The
// OpenSim comparison on a walking trial is tests/python/test_coordinate_forces_opensim.py.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "../test_support.hpp"
#include "neuromech/core/error.hpp"
#include "neuromech/io/osim_reader.hpp"
#include "neuromech/multibody/coordinate_forces.hpp"
#include "neuromech/multibody/dynamics.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

constexpr double kDeg = M_PI / 180.0;

// A cart on a slider along ground x carrying a pendulum on a pin about z; `forces` goes into its
// ForceSet.
std::string cartPendulumXml(const std::string& forces) {
    return R"(<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="cart_pendulum">
    <gravity>0 -9.81 0</gravity>
    <Ground name="ground"/>
    <BodySet>
      <objects>
        <Body name="cart"><mass>3</mass><mass_center>0 0 0</mass_center>
          <inertia>0.1 0.1 0.1 0 0 0</inertia></Body>
        <Body name="link"><mass>1.5</mass><mass_center>0 -0.4 0</mass_center>
          <inertia>0.05 0.01 0.05 0 0 0</inertia></Body>
      </objects>
    </BodySet>
    <JointSet>
      <objects>
        <SliderJoint name="rail">
          <socket_parent_frame>/ground</socket_parent_frame>
          <socket_child_frame>/bodyset/cart</socket_child_frame>
          <coordinates><Coordinate name="x"/></coordinates>
        </SliderJoint>
        <PinJoint name="hinge">
          <socket_parent_frame>/bodyset/cart</socket_parent_frame>
          <socket_child_frame>/bodyset/link</socket_child_frame>
          <coordinates><Coordinate name="theta"/></coordinates>
        </PinJoint>
      </objects>
    </JointSet>
    <ForceSet>
      <objects>
)" + forces +
           R"(
      </objects>
    </ForceSet>
  </Model>
</OpenSimDocument>
)";
}

const char* kLimitAndSpring = R"(
        <CoordinateLimitForce name="hinge_limit">
          <coordinate>theta</coordinate>
          <upper_stiffness>2</upper_stiffness><upper_limit>30</upper_limit>
          <lower_stiffness>4</lower_stiffness><lower_limit>-45</lower_limit>
          <damping>0.05</damping><transition>5</transition>
        </CoordinateLimitForce>
        <CoordinateLimitForce name="rail_stop">
          <coordinate>x</coordinate>
          <upper_stiffness>500</upper_stiffness><upper_limit>0.2</upper_limit>
          <lower_stiffness>800</lower_stiffness><lower_limit>-0.1</lower_limit>
          <damping>3</damping><transition>0.01</transition>
        </CoordinateLimitForce>
        <SpringGeneralizedForce name="rail_spring">
          <coordinate>x</coordinate>
          <stiffness>40</stiffness><rest_length>0.05</rest_length><viscosity>1.5</viscosity>
        </SpringGeneralizedForce>
        <SpringGeneralizedForce name="disabled">
          <appliesForce>false</appliesForce><coordinate>theta</coordinate>
          <stiffness>1000</stiffness>
        </SpringGeneralizedForce>)";

CoordinateLimitForceParams limitParams() {
    CoordinateLimitForceParams p;
    p.coordinate = 0;
    p.upperStiffness = 100.0;
    p.upperLimit = 0.5;
    p.lowerStiffness = 300.0;
    p.lowerLimit = -0.2;
    p.damping = 2.0;
    p.transition = 0.1;
    return p;
}

}  // namespace

TEST(CoordinateForces, QuinticStepIsSimbodysStepUp) {
    EXPECT_EQ(calcQuinticStep(-1.0), 0.0);
    EXPECT_EQ(calcQuinticStep(0.0), 0.0);
    EXPECT_DOUBLE_EQ(calcQuinticStep(0.5), 0.5);
    EXPECT_EQ(calcQuinticStep(1.0), 1.0);
    EXPECT_EQ(calcQuinticStep(2.0), 1.0);
    // 10 x^3 - 15 x^4 + 6 x^5, and its symmetry s(1 - x) = 1 - s(x).
    for (double x : {0.1, 0.25, 0.7, 0.9}) {
        EXPECT_NEAR(calcQuinticStep(x),
                    10 * std::pow(x, 3) - 15 * std::pow(x, 4) + 6 * std::pow(x, 5), 1e-14);
        EXPECT_NEAR(calcQuinticStep(1.0 - x), 1.0 - calcQuinticStep(x), 1e-14);
    }
    // Zero slope at both ends (central differences).
    const double h = 1e-6;
    EXPECT_NEAR((calcQuinticStep(h) - calcQuinticStep(-h)) / (2 * h), 0.0, 1e-9);
    EXPECT_NEAR((calcQuinticStep(1 + h) - calcQuinticStep(1 - h)) / (2 * h), 0.0, 1e-9);
}

TEST(CoordinateForces, LimitForceMatchesItsClosedForm) {
    const CoordinateLimitForceParams p = limitParams();
    // Within the limits: no force at any speed.
    for (double q : {-0.2, 0.0, 0.3, 0.5}) EXPECT_EQ(calcCoordinateLimitForce(p, q, 7.0), 0.0);
    // Past the transition: the full spring and damper.
    EXPECT_NEAR(calcCoordinateLimitForce(p, 0.7, 1.5), -100.0 * 0.2 - 2.0 * 1.5, 1e-12);
    EXPECT_NEAR(calcCoordinateLimitForce(p, -0.45, -1.0), 300.0 * 0.25 + 2.0 * 1.0, 1e-12);
    // Half-way through the transition: half the stiffness and half the damping.
    EXPECT_NEAR(calcCoordinateLimitForce(p, 0.55, 1.0), -0.5 * 100.0 * 0.05 - 0.5 * 2.0, 1e-12);
    EXPECT_NEAR(calcCoordinateLimitForce(p, -0.25, 0.0), 0.5 * 300.0 * 0.05, 1e-12);
    // A quarter through: the step's value 10/64 - 15/256 + 6/1024.
    const double s = calcQuinticStep(0.25);
    EXPECT_NEAR(calcCoordinateLimitForce(p, 0.525, -2.0), -100.0 * s * 0.025 + 2.0 * s * 2.0,
                1e-12);
}

TEST(CoordinateForces, SpringMatchesItsClosedForm) {
    SpringGeneralizedForceParams p;
    p.stiffness = 40.0;
    p.restLength = 0.05;
    p.viscosity = 1.5;
    EXPECT_NEAR(calcSpringGeneralizedForce(p, 0.3, -0.2), -40.0 * 0.25 + 1.5 * 0.2, 1e-12);
    EXPECT_EQ(calcSpringGeneralizedForce(p, 0.05, 0.0), 0.0);
}

TEST(CoordinateForces, ReaderConvertsTheFilesDegreesAndSkipsDisabledElements) {
    ModelPtr model = Model::build(readOsimString(cartPendulumXml(kLimitAndSpring), "cart.osim"));
    const CoordinateForces& f = model->coordinateForces();
    ASSERT_EQ(f.limits.size(), 2u);
    ASSERT_EQ(f.springs.size(), 1u);  // the disabled one left out
    EXPECT_EQ(f.elementNames(),
              (std::vector<std::string>{"hinge_limit", "rail_stop", "rail_spring"}));
    const CoordinateLimitForceParams& h = f.limits[0];
    EXPECT_EQ(h.coordinate, model->coordinateIndex("theta"));
    // Rotational: degrees and per-degree values in the file, radians inside.
    EXPECT_NEAR(h.upperLimit, 30 * kDeg, 1e-15);
    EXPECT_NEAR(h.lowerLimit, -45 * kDeg, 1e-15);
    EXPECT_NEAR(h.upperStiffness, 2 / kDeg, 1e-12);
    EXPECT_NEAR(h.lowerStiffness, 4 / kDeg, 1e-12);
    EXPECT_NEAR(h.damping, 0.05 / kDeg, 1e-12);
    EXPECT_NEAR(h.transition, 5 * kDeg, 1e-15);
    EXPECT_GT(h.line, 0);
    // Translational: meters as given.
    const CoordinateLimitForceParams& r = f.limits[1];
    EXPECT_EQ(r.coordinate, model->coordinateIndex("x"));
    EXPECT_EQ(r.upperLimit, 0.2);
    EXPECT_EQ(r.lowerStiffness, 800.0);
    EXPECT_EQ(r.transition, 0.01);
    EXPECT_EQ(f.springs[0].stiffness, 40.0);
    EXPECT_EQ(f.springs[0].restLength, 0.05);
    EXPECT_EQ(f.springs[0].viscosity, 1.5);
    EXPECT_CONTAINS(model->summary(),
                    "passive coordinate forces (applied in the dynamics): hinge_limit rail_stop "
                    "rail_spring");
}

TEST(CoordinateForces, ReaderErrorsNameTheElementAndTheValue) {
    const auto build = [](const std::string& force) {
        return thrownMessage<std::invalid_argument>(
            [&] { Model::build(readOsimString(cartPendulumXml(force), "bad.osim")); });
    };
    const std::string open = "<CoordinateLimitForce name=\"lim\"><coordinate>";
    const std::string close = "</CoordinateLimitForce>";
    std::string msg = build(open + "phi</coordinate>" + close);
    EXPECT_CONTAINS(msg, "bad.osim:");
    EXPECT_CONTAINS(msg, "CoordinateLimitForce 'lim': <coordinate> 'phi' is not a coordinate");
    EXPECT_CONTAINS(build(open + "theta</coordinate><upper_stiffness>0</upper_stiffness>" + close),
                    "upper_stiffness must be > 0, found 0");
    EXPECT_CONTAINS(build(open + "theta</coordinate><transition>-1</transition>" + close),
                    "transition must be > 0, found -1");
    EXPECT_CONTAINS(build(open + "theta</coordinate><damping>-2</damping>" + close),
                    "damping must be >= 0, found -2");
    EXPECT_CONTAINS(build(open +
                          "theta</coordinate><upper_limit>10</upper_limit>"
                          "<lower_limit>20</lower_limit>" +
                          close),
                    "lower_limit 20 is above upper_limit 10");
    EXPECT_CONTAINS(build("<SpringGeneralizedForce name=\"s\"><coordinate>x</coordinate>"
                          "<stiffness>stiff</stiffness></SpringGeneralizedForce>"),
                    "SpringGeneralizedForce 's': <stiffness> holds 'stiff', not a number");
}

TEST(CoordinateForces, InverseAndForwardDynamicsApplyThem) {
    ModelPtr with = Model::build(readOsimString(cartPendulumXml(kLimitAndSpring), "cart.osim"));
    ModelPtr without = Model::build(readOsimString(cartPendulumXml(""), "cart.osim"));
    ASSERT_TRUE(without->coordinateForces().empty());
    Data dw(*with), d0(*without);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    const int x = with->coordinateIndex("x"), th = with->coordinateIndex("theta");
    // Poses on either side of every limit and inside its transitions.
    for (const auto& [qx, qt] : {std::pair{0.0, 0.0},
                                 {0.205, 32 * kDeg},
                                 {0.25, -60 * kDeg},
                                 {-0.104, -47 * kDeg},
                                 {-0.3, 80 * kDeg}}) {
        Eigen::VectorXd q(2), u(2), qdd(2);
        q[x] = qx;
        q[th] = qt;
        u << U(rng), U(rng);
        qdd << U(rng), U(rng);
        // The closed forms of the three elements.
        const CoordinateForces& f = with->coordinateForces();
        Eigen::VectorXd F = Eigen::VectorXd::Zero(2);
        F[th] += calcCoordinateLimitForce(f.limits[0], q[th], u[th]);
        F[x] += calcCoordinateLimitForce(f.limits[1], q[x], u[x]) +
                calcSpringGeneralizedForce(f.springs[0], q[x], u[x]);
        setState(*with, dw, q, u);
        setState(*without, d0, q, u);
        computeInverseDynamics(*with, dw, qdd);
        computeInverseDynamics(*without, d0, qdd);
        EXPECT_LT((dw.tau - (d0.tau - F)).norm(), 1e-12) << dw.tau.transpose();
        // Forward dynamics of the inverse dynamics' torques gives the accelerations back.
        const Eigen::VectorXd tau = dw.tau;
        computeForwardDynamics(*with, dw, tau);
        EXPECT_LT((dw.qdd - qdd).norm(), 1e-10) << dw.qdd.transpose();
        // A mask selects elements (elementNames order).
        Eigen::VectorXd only = Eigen::VectorXd::Zero(2);
        const std::vector<bool> mask = {false, false, true};
        addCoordinateForces(f, q, u, only, &mask);
        EXPECT_NEAR(only[x], calcSpringGeneralizedForce(f.springs[0], q[x], u[x]), 1e-15);
        EXPECT_EQ(only[th], 0.0);
    }
    const std::vector<bool> shortMask = {true};
    Eigen::VectorXd out = Eigen::VectorXd::Zero(2);
    EXPECT_THROW(addCoordinateForces(with->coordinateForces(), out, out, out, &shortMask),
                 std::invalid_argument);
}

TEST(CoordinateForces, LockingACoordinateRemovesTheForcesOnIt) {
    const ModelSpec spec = readOsimString(cartPendulumXml(kLimitAndSpring), "cart.osim");
    ModelPtr locked = Model::build(lockCoordinates(spec, {"x"}));
    const CoordinateForces& f = locked->coordinateForces();
    EXPECT_EQ(f.elementNames(), (std::vector<std::string>{"hinge_limit"}));
    EXPECT_EQ(f.limits[0].coordinate, locked->coordinateIndex("theta"));
}

TEST(CoordinateForces, ExpressionBasedCoordinateForceIsItsExpressionOfQAndQdot) {
    const std::string force = R"(
        <ExpressionBasedCoordinateForce name="hinge_expr">
          <coordinate>theta</coordinate>
          <expression>-3*q - 0.2*qdot + 4*step(q - 1)</expression>
        </ExpressionBasedCoordinateForce>
        <ExpressionBasedCoordinateForce name="unset"><coordinate>x</coordinate>
          <expression></expression></ExpressionBasedCoordinateForce>)";
    ModelPtr with = Model::build(readOsimString(cartPendulumXml(force), "expr.osim"));
    ModelPtr without = Model::build(readOsimString(cartPendulumXml(""), "expr.osim"));
    EXPECT_EQ(with->coordinateForces().elementNames(),
              (std::vector<std::string>{"hinge_expr", "unset"}));
    const int th = with->coordinateIndex("theta");
    Data dw(*with), d0(*without);
    for (double qt : {0.3, 1.2}) {
        Eigen::VectorXd q = Eigen::VectorXd::Zero(2), u(2), qdd(2);
        q[th] = qt;
        u << 0.4, -0.9;
        qdd << 0.1, 0.2;
        const double F = -3 * qt - 0.2 * u[th] + (qt >= 1 ? 4.0 : 0.0);
        setState(*with, dw, q, u);
        setState(*without, d0, q, u);
        computeInverseDynamics(*with, dw, qdd);
        computeInverseDynamics(*without, d0, qdd);
        Eigen::VectorXd want = d0.tau;
        want[th] -= F;  // the unset expression is OpenSim's default "0.0"
        EXPECT_LT((dw.tau - want).norm(), 1e-12) << qt;
    }
    const std::string msg = thrownMessage<std::invalid_argument>([] {
        Model::build(readOsimString(
            cartPendulumXml("<ExpressionBasedCoordinateForce name=\"bad\"><coordinate>theta"
                            "</coordinate><expression>-k*q</expression>"
                            "</ExpressionBasedCoordinateForce>"),
            "bad.osim"));
    });
    EXPECT_CONTAINS(msg, "bad.osim:");
    EXPECT_CONTAINS(msg,
                    "ExpressionBasedCoordinateForce 'bad': expression '-k*q': unknown "
                    "variable 'k' (the variables are q, qdot) at character 2");
}
