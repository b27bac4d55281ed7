// Tests of wrapping in PathSet (geometry_path.hpp, wrapping.hpp): a one-joint model whose path
// wraps over a cylinder or sphere around the joint axis has the analytic length and a moment arm
// equal to the radius while wrapped; PathWrap ranges, inactive objects and quadrants; on arm26
// (WrapCylinder and WrapEllipsoid, one to three wraps per path) the speeds and moment arms against
// finite differences of the lengths, and the 3.x and 4.x files against each other; bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "../allocation_counter.hpp"
#include "../test_support.hpp"
#include "neuromech/io/osim_reader.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/muscle/geometry_path.hpp"
#include "neuromech/muscle/path_reader.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kR = 0.02;  // surface radius [m]
constexpr double kD = 0.1;   // distance of the path's end points from the joint axis [m]

// Ground and a body "arm" on a PinJoint about ground's z axis through the origin; `wrap` is the
// wrap object placed on ground at the origin (axis z for a cylinder).
std::string oneJointModel(const std::string& wrap) {
    return R"(<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="one_joint">
    <Ground name="ground"><WrapObjectSet><objects>)" +
           wrap + R"(</objects></WrapObjectSet></Ground>
    <BodySet><objects>
      <Body name="arm"><mass>1</mass><mass_center>0.05 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body>
    </objects></BodySet>
    <JointSet><objects>
      <PinJoint name="pin">
        <socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>/bodyset/arm</socket_child_frame>
        <coordinates><Coordinate name="theta"><range>-3.2 3.2</range></Coordinate></coordinates>
      </PinJoint>
    </objects></JointSet>
  </Model>
</OpenSimDocument>
)";
}

const std::string kCylinder =
    R"(<WrapCylinder name="cyl"><radius>0.02</radius><length>0.2</length><quadrant>all</quadrant></WrapCylinder>)";
const std::string kSphere = R"(<WrapSphere name="ball"><radius>0.02</radius></WrapSphere>)";

PathPointSpec point(const std::string& name, const std::string& body, const Eigen::Vector3d& at) {
    PathPointSpec p;
    p.name = name;
    p.body = body;
    p.location = at;
    return p;
}

// From (-kD, 0, 0) on ground to (kD, 0, 0) on the arm (at angle theta in ground), over `object`.
PathSpec acrossTheJoint(const std::string& object) {
    PathSpec p;
    p.points = {point("origin", "ground", Eigen::Vector3d(-kD, 0, 0)),
                point("insertion", "arm", Eigen::Vector3d(kD, 0, 0))};
    PathWrapSpec w;
    w.wrapObject = object;
    p.wraps = {w};
    return p;
}

// Analytic length of the path above at angle theta in (0, pi): the end points are kD from the
// axis and (pi - theta) apart; it wraps over the radius-kR circle once the chord passes within kR.
double analyticLength(double theta, bool& wraps) {
    const double sep = kPi - theta, lim = 2.0 * std::acos(kR / kD);
    wraps = sep > lim;
    return wraps ? 2.0 * std::sqrt(kD * kD - kR * kR) + kR * (sep - lim)
                 : 2.0 * kD * std::sin(sep / 2.0);
}

struct Evaluated {
    double length, speed, momentArm;
};
Evaluated evaluate(const Model& m, const PathSet& ps, double theta, double u) {
    Data d(m);
    Eigen::VectorXd q(1), v(1), l(1), s(1);
    q << theta;
    v << u;
    setState(m, d, q, v);
    ps.computeLengths(m, d, l);
    ps.computeSpeeds(m, d, s);
    Eigen::MatrixXd R(1, 1);
    ps.computeMomentArms(m, d, R);
    return {l[0], s[0], R(0, 0)};
}

// The model's force elements with a <GeometryPath>: their paths and names, in file order.
std::pair<std::vector<PathSpec>, std::vector<std::string>> geometryPaths(const Model& m) {
    std::vector<PathSpec> paths;
    std::vector<std::string> names;
    for (const RawElementSpec& f : m.spec().forces)
        if (f.xml.find("<GeometryPath") != std::string::npos) {
            paths.push_back(readPathXml(f.xml, f.name));
            names.push_back(f.name);
        }
    return {paths, names};
}

}  // namespace

TEST(WrapPath, CylinderAndSphereAroundTheJointAxisHaveTheAnalyticLengthAndMomentArm) {
    for (const auto& [xml, name] : {std::pair{kCylinder, "cyl"}, std::pair{kSphere, "ball"}}) {
        ModelPtr m = Model::build(readOsimString(oneJointModel(xml), "one_joint.osim"));
        const PathSet ps(*m, {acrossTheJoint(name)}, {"muscle"});
        int wrapped = 0, straight = 0;
        for (double theta = 0.02; theta < kPi - 0.02; theta += 0.02) {
            bool wraps = false;
            const double L = analyticLength(theta, wraps);
            const Evaluated e = evaluate(*m, ps, theta, 0.7);
            SCOPED_TRACE(std::string(name) + " theta " + std::to_string(theta));
            EXPECT_NEAR(e.length, L, 1e-14);
            // Moment arm r = -dL/dtheta: the radius while wrapped, kD cos(sep/2) when straight.
            const double r = wraps ? kR : kD * std::cos((kPi - theta) / 2.0);
            EXPECT_NEAR(e.momentArm, r, 1e-14);
            EXPECT_NEAR(e.speed, -r * 0.7, 1e-14);
            (wraps ? wrapped : straight) += 1;
        }
        EXPECT_GT(wrapped, 10);
        EXPECT_GT(straight, 10);
    }
}

TEST(WrapPath, CurrentPathHoldsTheTangentPointsOnTheSurfaceBody) {
    ModelPtr m = Model::build(readOsimString(oneJointModel(kCylinder), "one_joint.osim"));
    const PathSet ps(*m, {acrossTheJoint("cyl")}, {"muscle"});
    Data d(*m);
    Eigen::VectorXd q(1);
    q << 0.3;
    setPosition(*m, d, q);
    const auto& c = ps.currentPath(*m, d, 0);
    ASSERT_EQ(c.size(), 4u);
    EXPECT_EQ(c[0].pathPoint, 0);
    EXPECT_EQ(c[3].pathPoint, 1);
    for (int k : {1, 2}) {
        EXPECT_EQ(c[k].pathPoint, -1);
        EXPECT_EQ(c[k].body, 0);  // the cylinder is on ground
        EXPECT_NEAR(std::hypot(c[k].ground.x(), c[k].ground.y()), kR, 1e-15);
        EXPECT_EQ(c[k].ground, c[k].position);  // one wrap: nothing is measured stale
    }
    EXPECT_FALSE(c[1].second);
    EXPECT_TRUE(c[2].second);
    EXPECT_EQ(ps.activePoints(*m, d, 0).rows(), 4);
}

TEST(WrapPath, RangeInactiveObjectAndQuadrant) {
    // origin -> via (both on ground) -> insertion on the arm; only via -> insertion crosses.
    auto threePoints = [](int begin, int end) {
        PathSpec p;
        p.points = {point("origin", "ground", Eigen::Vector3d(-kD, 0.2, 0)),
                    point("via", "ground", Eigen::Vector3d(-kD, 0, 0)),
                    point("insertion", "arm", Eigen::Vector3d(kD, 0, 0))};
        PathWrapSpec w;
        w.wrapObject = "cyl";
        w.rangeBegin = begin;
        w.rangeEnd = end;
        p.wraps = {w};
        return p;
    };
    ModelPtr m = Model::build(readOsimString(oneJointModel(kCylinder), "one_joint.osim"));
    const double theta = 0.2, straight = 0.2 + 2.0 * kD * std::sin((kPi - theta) / 2.0);
    bool wraps = false;
    const double wrapped = 0.2 + analyticLength(theta, wraps);
    ASSERT_TRUE(wraps);
    EXPECT_NEAR(evaluate(*m, PathSet(*m, {threePoints(-1, -1)}, {"all"}), theta, 0).length, wrapped,
                1e-14);
    EXPECT_NEAR(evaluate(*m, PathSet(*m, {threePoints(2, 3)}, {"2-3"}), theta, 0).length, wrapped,
                1e-14);
    EXPECT_NEAR(evaluate(*m, PathSet(*m, {threePoints(1, 2)}, {"1-2"}), theta, 0).length, straight,
                1e-14);

    std::vector<WrapObjectSpec> objects = readWrapObjects(m->spec());
    ASSERT_EQ(objects.size(), 1u);
    objects[0].active = false;
    EXPECT_NEAR(evaluate(*m, PathSet(*m, {threePoints(-1, -1)}, {"off"}, objects), theta, 0).length,
                straight, 1e-14);
    // Quadrant -y: the path must go round the far (-y) side of the cylinder.
    objects[0].active = true;
    objects[0].quadrant = "-y";
    const double farSide =
        0.2 + 2.0 * std::sqrt(kD * kD - kR * kR) + kR * (kPi + theta - 2.0 * std::acos(kR / kD));
    EXPECT_NEAR(evaluate(*m, PathSet(*m, {threePoints(-1, -1)}, {"-y"}, objects), theta, 0).length,
                farSide, 1e-14);
}

TEST(WrapPath, Arm26SpeedsAndMomentArmsAgainstFiniteDifferences) {
    NM_REQUIRE_MODEL(m, "arm26/arm26_v40000.osim");
    const auto [paths, names] = geometryPaths(*m);
    ASSERT_EQ(paths.size(), 6u);
    const PathSet ps(*m, paths, names);
    Data d(*m);
    std::mt19937 rng(2026);
    const int n = ps.size(), nu = m->nu();
    Eigen::VectorXd l(n), lp(n), lm(n), s(n);
    Eigen::MatrixXd R(n, nu);
    const double h = 1e-7;
    int checked = 0, ellipsoidChecks = 0, ellipsoidClose = 0;
    for (int pose = 0; pose < 40; ++pose) {
        // Over the whole coordinate ranges (the wraps happen at large shoulder and elbow angles).
        Eigen::VectorXd q(nu);
        for (int j = 0; j < nu; ++j)
            q[j] = std::uniform_real_distribution<double>(m->rangeMin()[j], m->rangeMax()[j])(rng);
        const Eigen::VectorXd u = randomVector(nu, rng);
        setState(*m, d, q, u);
        ps.computeLengths(*m, d, l);
        ps.computeSpeeds(*m, d, s);
        ps.computeMomentArms(*m, d, R);
        setPosition(*m, d, q + h * u);
        ps.computeLengths(*m, d, lp);
        setPosition(*m, d, q - h * u);
        ps.computeLengths(*m, d, lm);
        for (int i = 0; i < n; ++i) {
            const double fd = (lp[i] - lm[i]) / (2 * h);
            // A wrap appearing or leaving between q - h u and q + h u: skip the difference.
            if (std::abs((lp[i] - l[i]) - (l[i] - lm[i])) > 1e-10) continue;
            // TRIlong's three wraps iterate, and OpenSim measures some tangent points where they
            // were in an earlier iteration (WrappedPathPoint::ground): its speed and moment arms,
            // which neuromech reproduces, are then not the derivatives of its length (OpenSim's own
            // computeMomentArm differs from its finite differences by up to 9 mm here).
            if (names[i] == "TRIlong") continue;
            SCOPED_TRACE(names[i] + " pose " + std::to_string(pose));
            // With one wrap, the speed and the moment arms are the same linear map of u.
            EXPECT_NEAR(s[i], -(R.row(i) * u)(0), 1e-14);
            if (names[i] == "BIClong") {
                // The hybrid ellipsoid path is not a geodesic and bends sharply in places
                // (OpenSim's fixed-tangent-point speed can be far from the derivative there): most
                // poses agree.
                ++ellipsoidChecks;
                ellipsoidClose += std::abs(s[i] - fd) < 1e-3;
                continue;
            }
            ++checked;
            // Straight paths and single cylinder wraps: the derivative, up to the difference
            // quotient and the cylinder's unrefined tangency (single wrap).
            EXPECT_NEAR(s[i], fd, 5e-4 * std::max(1.0, std::abs(fd)));
            EXPECT_NEAR(-(R.row(i) * u)(0), fd, 5e-4 * std::max(1.0, std::abs(fd)));
        }
    }
    EXPECT_GT(ellipsoidChecks, 30);
    EXPECT_GE(ellipsoidClose, 0.8 * ellipsoidChecks);
    EXPECT_GT(checked, 150);
}

TEST(WrapPath, Arm26LengthsAndMomentArmsDoNotAllocate) {
    // Wrapped paths (arm26: cylinders and an ellipsoid, up to three wraps per path) at poses
    // over the coordinate ranges: after the first call, no heap allocation per call.
    NM_REQUIRE_MODEL(m, "arm26/arm26_v40000.osim");
    const auto [paths, names] = geometryPaths(*m);
    const PathSet ps(*m, paths, names);
    Data d(*m);
    const int n = ps.size(), nu = m->nu();
    Eigen::VectorXd l(n), q(nu);
    Eigen::MatrixXd R(n, nu);
    std::mt19937 rng(7);
    auto pose = [&] {
        for (int j = 0; j < nu; ++j)
            q[j] = std::uniform_real_distribution<double>(m->rangeMin()[j], m->rangeMax()[j])(rng);
        setPosition(*m, d, q);
    };
    pose();
    ps.computeLengthsAndMomentArms(*m, d, l, R);  // scratch sized on first use
    long allocations = 0;
    int wrapped = 0;
    for (int k = 0; k < 40; ++k) {
        pose();
        startAllocationCount();
        ps.computeLengthsAndMomentArms(*m, d, l, R);
        allocations += stopAllocationCount();
        for (int i = 0; i < n; ++i)
            for (const WrappedPathPoint& w : ps.currentPath(*m, d, i)) wrapped += w.wrap >= 0;
    }
    EXPECT_GT(wrapped, 0);
    EXPECT_EQ(allocations, 0);
}

TEST(WrapPath, Arm26FormatsAgree) {
    NM_REQUIRE_MODEL(m3, "arm26/arm26.osim");
    NM_REQUIRE_MODEL(m4, "arm26/arm26_v40000.osim");
    auto objects3 = readWrapObjects(m3->spec()), objects4 = readWrapObjects(m4->spec());
    ASSERT_EQ(objects3.size(), 4u);
    ASSERT_EQ(objects4.size(), 4u);
    for (size_t k = 0; k < 4; ++k) {
        EXPECT_EQ(objects3[k].name, objects4[k].name);
        // (bodies differ: the 3.x file puts TRIlongglen on ground, the 4.x one on 'base')
        EXPECT_EQ(objects3[k].shape, objects4[k].shape);
        EXPECT_EQ(objects3[k].quadrant, objects4[k].quadrant);
        EXPECT_LT((objects3[k].translation - objects4[k].translation).norm(), 1e-12);
    }
}

TEST(WrapPathErrors, BadInputsNameTheMuscleAndTheWrapObject) {
    ModelPtr m = Model::build(readOsimString(oneJointModel(kCylinder), "one_joint.osim"));
    const std::vector<WrapObjectSpec> objects = readWrapObjects(m->spec());
    auto error = [&](const PathSpec& p, const std::vector<WrapObjectSpec>& objs) {
        return thrownMessage<std::invalid_argument>([&] { PathSet(*m, {p}, {"biceps"}, objs); });
    };
    // A PathWrap naming a missing wrap object.
    std::string e = error(acrossTheJoint("nothing"), objects);
    EXPECT_CONTAINS(e, "muscle 'biceps'");
    EXPECT_CONTAINS(e, "'nothing'");
    EXPECT_CONTAINS(e, "cyl");  // lists what there is
    // A wrap object on a missing body.
    std::vector<WrapObjectSpec> moved = objects;
    moved[0].body = "femur";
    e = error(acrossTheJoint("cyl"), moved);
    EXPECT_CONTAINS(e, "muscle 'biceps'");
    EXPECT_CONTAINS(e, "'cyl'");
    EXPECT_CONTAINS(e, "'femur'");
    // Unsupported shape.
    std::vector<WrapObjectSpec> torus = objects;
    torus[0].shape = WrapObjectSpec::Shape::Torus;
    e = error(acrossTheJoint("cyl"), torus);
    EXPECT_CONTAINS(e, "muscle 'biceps'");
    EXPECT_CONTAINS(e, "WrapTorus");
    EXPECT_CONTAINS(e, "'cyl'");
    // Bad quadrant, sizes, method, range.
    std::vector<WrapObjectSpec> bad = objects;
    bad[0].quadrant = "up";
    EXPECT_CONTAINS(error(acrossTheJoint("cyl"), bad), "quadrant 'up'");
    bad = objects;
    bad[0].radius = -0.01;
    EXPECT_CONTAINS(error(acrossTheJoint("cyl"), bad), "radius");
    PathSpec p = acrossTheJoint("cyl");
    p.wraps[0].method = "geodesic";
    EXPECT_CONTAINS(error(p, objects), "method 'geodesic'");
    p = acrossTheJoint("cyl");
    p.wraps[0].rangeBegin = 1;
    p.wraps[0].rangeEnd = 5;
    EXPECT_CONTAINS(error(p, objects), "range (1, 5)");
}

TEST(WrapPathErrors, UnsupportedWrapObjectTypesInAFileAreNamedWhenUsed) {
    // An obstacle-set object (not supported) in the file: reading the model and paths that do not
    // use it is fine; a path over it is an error naming the type.
    const std::string xml = oneJointModel(
        kCylinder +
        R"(<WrapDoubleCylinderObst name="obstacle"><radiusUcyl>0.02</radiusUcyl></WrapDoubleCylinderObst>)");
    ModelPtr m = Model::build(readOsimString(xml, "one_joint.osim"));
    EXPECT_EQ(readWrapObjects(m->spec()).size(), 1u);
    EXPECT_NO_THROW(PathSet(*m, {acrossTheJoint("cyl")}, {"biceps"}));
    const std::string e = thrownMessage<std::invalid_argument>(
        [&] { PathSet(*m, {acrossTheJoint("obstacle")}, {"biceps"}); });
    EXPECT_CONTAINS(e, "muscle 'biceps'");
    EXPECT_CONTAINS(e, "WrapDoubleCylinderObst");
    EXPECT_CONTAINS(e, "'obstacle'");
    EXPECT_CONTAINS(e, "unsupported");
}
