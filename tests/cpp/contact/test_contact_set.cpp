// ContactSet: reading contact from .osim (2D_gait's SmoothSphereHalfSpaceForce, inline
// HuntCrossleyForce), the force laws against analytic identities (Hertz energy, friction
// limits, finite differences), center of pressure, and clear errors on bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_support.hpp"
#include "contact_models.hpp"
#include "neuromech/contact/contact_set.hpp"
#include "neuromech/io/osim_reader.hpp"

using namespace neuromech;

namespace {

std::shared_ptr<const Model> ballModel(ModelSpec& spec, double k, double c, double mu) {
    spec = readOsimString(test::planarBodyOsim(
        2.0, 0.002, 0.3, test::sphereXml("ball", "body", "0 0 0", 0.05),
        test::huntCrossleyXml("hc", "ball floor", k, c, mu, 0.5 * mu, 0.1, 0.05)));
    return Model::build(spec);
}

void expectThrowsWith(const std::function<void()>& f, const std::string& text) {
    try {
        f();
        FAIL() << "no exception; expected one mentioning " << text;
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
}

}  // namespace

TEST(HuntCrossley, HertzForceIsTheGradientOfItsEnergy) {
    HuntCrossleyParameters p;
    p.sphere = {2e6, 0, 0, 0, 0};
    p.halfSpace = {5e6, 0, 0, 0, 0};  // unequal: the contact point shifts toward the softer
    SphereHalfSpaceGeometry g;
    g.radius = 0.04;
    g.normal = Eigen::Vector3d(0.1, 1, -0.2).normalized();
    g.planePoint = Eigen::Vector3d(0.3, -0.1, 0.2);
    for (double depth : {1e-4, 1e-3, 4e-3}) {
        const double h = 1e-7;
        auto at = [&](double d) {
            g.center = g.planePoint + (g.radius - d) * g.normal +
                       Eigen::Vector3d(0.05, 0, 0.02).cross(g.normal);
            return calcHuntCrossleyForce(p, g);
        };
        const PointContactForce f = at(depth);
        ASSERT_TRUE(f.active);
        EXPECT_NEAR(f.depth, depth, 1e-15);
        const double dE = (at(depth + h).potentialEnergy - at(depth - h).potentialEnergy) / (2 * h);
        EXPECT_NEAR(f.force.dot(g.normal), dE, 1e-6 * dE);
        EXPECT_NEAR((f.force - f.force.dot(g.normal) * g.normal).norm(), 0.0,
                    1e-12 * f.force.norm());
        at(depth);  // back to the pose of f
        // The point lies between the surfaces: depth * k1/(k1+k2) of the softer's share below
        // the sphere's lowest point (Simbody's series-spring split).
        const double k1 = std::pow(5e6, 2.0 / 3), k2 = std::pow(2e6, 2.0 / 3);
        const Eigen::Vector3d lowest = g.center - g.radius * g.normal;
        EXPECT_NEAR((f.point - lowest).dot(g.normal), depth * k1 / (k1 + k2), 1e-15);
    }
    g.center = g.planePoint + 1.01 * g.radius * g.normal;
    EXPECT_FALSE(calcHuntCrossleyForce(p, g).active);
}

TEST(HuntCrossley, StribeckFrictionLimits) {
    HuntCrossleyParameters p;
    p.sphere = p.halfSpace = {1e6, 0.5, 0.9, 0.6, 0.05};
    p.transitionVelocity = 0.01;
    SphereHalfSpaceGeometry g;
    g.radius = 0.05;
    g.center = Eigen::Vector3d(0, 0.048, 0);
    for (double vs : {0.005, 0.01, 2.0}) {
        g.sphereMotion.velocity = Eigen::Vector3d(vs, -0.1, 0);  // sliding in +x, approaching
        const PointContactForce f = calcHuntCrossleyForce(p, g);
        const double fn = f.force.y();
        // fn = fH (1 + 1.5 c vn) with vn = 0.1
        const double k = 0.5 * std::pow(1e6, 2.0 / 3), d = 0.002;
        EXPECT_NEAR(fn, 4.0 / 3 * k * d * std::sqrt(0.05 * k * d) * (1 + 1.5 * 0.5 * 0.1),
                    1e-9 * fn);
        const double vr = vs / 0.01;
        const double mu = std::min(vr, 1.0) * (0.6 + 2 * (0.9 - 0.6) / (1 + vr * vr)) + 0.05 * vs;
        EXPECT_NEAR(f.force.x(), -mu * fn, 1e-12 * fn) << vs;
        if (vs == 0.01) EXPECT_NEAR(-f.force.x() / fn, 0.9 + 0.05 * 0.01, 1e-12);  // peak = static
    }
}

TEST(SmoothSphereHalfSpace, ApproachesHertzDeepInContact) {
    SmoothSphereHalfSpaceParameters p;
    p.stiffness = 1e6;
    p.constantContactForce = 0;  // no smoothing offset: exactly Hertz times tanh factors
    SphereHalfSpaceGeometry g;
    g.sphereMotion.velocity = Eigen::Vector3d(0.1, 0, 0);  // v_slip = 0 would be 0/0 with cf = 0
    g.radius = 0.03;
    const double d = 0.02;  // bd d = 6: tanh ~ 1 - 1.2e-5
    g.center = Eigen::Vector3d(0, g.radius - d, 0);
    const PointContactForce f = calcSmoothSphereHalfSpaceForce(p, g);
    const double k = 0.5 * std::pow(1e6, 2.0 / 3);
    const double hertz = 4.0 / 3 * k * std::sqrt(g.radius * k) * std::pow(d, 1.5);
    EXPECT_NEAR(f.force.y(), hertz * (0.5 + 0.5 * std::tanh(300 * d)), 1e-12 * hertz);
    EXPECT_NEAR(f.force.y(), hertz, 2e-5 * hertz);
    // Far above the ground the force vanishes smoothly.
    g.center.y() = 0.5;
    p.constantContactForce = 1e-5;
    EXPECT_LT(std::abs(calcSmoothSphereHalfSpaceForce(p, g).force.y()), 1e-100);
}

TEST(ContactSet, ReadsGait2dSmoothContacts) {
    NM_REQUIRE_SPEC(spec, "gait2d/2D_gait.osim");
    const ContactSpec cs = readContactSpec(*spec);
    ASSERT_EQ(cs.spheres.size(), 4u);
    ASSERT_EQ(cs.halfSpaces.size(), 1u);
    ASSERT_EQ(cs.forces.size(), 4u);
    EXPECT_EQ(cs.forces[0].model, ContactForceModel::SmoothSphereHalfSpace);
    EXPECT_EQ(cs.forces[0].sphere, "heel_r");
    EXPECT_DOUBLE_EQ(cs.forces[0].smooth.stiffness, 3067776);
    EXPECT_DOUBLE_EQ(cs.forces[0].smooth.transitionVelocity, 0.2);
    const auto model = Model::build(*spec);
    const ContactSet set(*model, cs);
    EXPECT_EQ(set.numGroups(), 2);  // calcn_r, calcn_l
    EXPECT_EQ(set.groupNames()[0], "calcn_r");
}

TEST(ContactSet, CenterOfPressureAndMoment) {
    ModelSpec spec;
    spec = readOsimString(
        test::planarBodyOsim(10.0, 0.1, 0.05,
                             test::sphereXml("a", "body", "-0.1 0 0", 0.05) +
                                 test::sphereXml("b", "body", "0.2 0 0", 0.05),
                             test::huntCrossleyXml("hc", "a b floor", 1e6, 0, 0, 0, 0, 0.1)));
    const auto model = Model::build(spec);
    const ContactSet set(*model, readContactSpec(spec));
    ASSERT_EQ(set.numForces(), 2);
    EXPECT_EQ(set.forceNames()[0], "hc/a");
    Data d(*model);
    Eigen::VectorXd q(3), u = Eigen::VectorXd::Zero(3);
    q << 0.02, 0.3, 0.045;  // tilted: a deeper than b
    setState(*model, d, q, u);
    ContactData out = set.makeData();
    BodyForces f = BodyForces::Zero(model->numBodies(), 6);
    set.computeForces(*model, d, 0.0, out, &f);
    ASSERT_TRUE(out.contacts[0].active && out.contacts[1].active);
    const double fa = out.contacts[0].force.y(), fb = out.contacts[1].force.y();
    const double xa = out.contacts[0].point.x(), xb = out.contacts[1].point.x();
    EXPECT_NEAR(out.groupCenterOfPressure(0, 0), (fa * xa + fb * xb) / (fa + fb), 1e-12);
    EXPECT_NEAR(out.groupCenterOfPressure(0, 1), 0.0, 1e-15);
    EXPECT_NEAR(out.groupForce(0, 1), fa + fb, 1e-9);
    // Body force: torque about the body origin of the two point forces.
    const Eigen::Vector3d o(0.3, 0.045, 0);
    const double tz = ((out.contacts[0].point - o).cross(out.contacts[0].force) +
                       (out.contacts[1].point - o).cross(out.contacts[1].force))
                          .z();
    EXPECT_NEAR(f(1, 2), tz, 1e-9);
}

TEST(ContactSet, BadInputsAreClearErrors) {
    ModelSpec spec;
    auto model = ballModel(spec, 1e6, 0, 0);
    ContactSpec cs = readContactSpec(spec);
    ContactSpec bad = cs;
    bad.spheres[0].body = "no_such_body";
    expectThrowsWith([&] { ContactSet(*model, bad); }, "no_such_body");
    bad = cs;
    bad.forces[0].huntCrossley.sphere.stiffness = -1;
    expectThrowsWith([&] { ContactSet(*model, bad); }, "stiffness");
    bad = cs;
    bad.forces[0].sphere = "nope";
    expectThrowsWith([&] { ContactSet(*model, bad); }, "no contact sphere named 'nope'");
    // In the file: a sphere on a missing body, a negative stiffness.
    expectThrowsWith(
        [] {
            readContactSpec(
                readOsimString(test::planarBodyOsim(
                                   1, 0.01, 0.3, test::sphereXml("s", "femur", "0 0 0", 0.05), ""),
                               "bad.osim"));
        },
        "femur");
    expectThrowsWith(
        [] {
            readContactSpec(readOsimString(
                test::planarBodyOsim(1, 0.01, 0.3, test::sphereXml("s", "body", "0 0 0", 0.05),
                                     test::huntCrossleyXml("hc", "s floor", -5, 0, 0, 0, 0, 0.1)),
                "bad.osim"));
        },
        "stiffness must be finite and >= 0, got -5");
}
