// Tests of Model::build (model.hpp) on ModelSpecs written in code: joint kinematics against
// hand-derived transforms, coordinate order and lookups, defaults, and the build errors that
// name the element at fault.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "../test_support.hpp"
#include "neuromech/multibody/kinematics.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

BodySpec body(const std::string& name, double mass = 1.0) {
    BodySpec b;
    b.name = name;
    b.mass = mass;
    b.massCenter = Eigen::Vector3d(0.01, -0.2, 0.03);
    b.inertia << 0.02, 0.015, 0.01, 0.001, -0.002, 0.0005;
    return b;
}

CoordinateSpec coord(const std::string& name, bool rotational = true, double def = 0.0) {
    CoordinateSpec c;
    c.name = name;
    c.rotational = rotational;
    c.defaultValue = def;
    return c;
}

JointSpec joint(const std::string& name, JointType type, const std::string& parent,
                const std::string& child, std::vector<CoordinateSpec> coords = {}) {
    JointSpec j;
    j.name = name;
    j.type = type;
    j.parentFrame.name = parent + "_offset";
    j.parentFrame.body = parent;
    j.childFrame.name = child + "_offset";
    j.childFrame.body = child;
    j.coordinates = std::move(coords);
    return j;
}

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double angle) {
    return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}
const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                      Z = Eigen::Vector3d::UnitZ();

// Builds ground -> `b` through a single joint with identity frames and returns X_GB at q.
Eigen::Isometry3d singleJointPose(JointSpec j, const Eigen::VectorXd& q) {
    ModelSpec spec;
    spec.name = "single";
    spec.bodies.push_back(body("b"));
    spec.joints.push_back(std::move(j));
    ModelPtr m = Model::build(spec);
    Data d(*m);
    setPosition(*m, d, q);
    return calcBodyTransform(*m, d, 1);
}

void expectPose(const Eigen::Isometry3d& actual, const Eigen::Matrix3d& R, const Eigen::Vector3d& p,
                const std::string& what) {
    EXPECT_LT((actual.linear() - R).cwiseAbs().maxCoeff(), 1e-14) << what << "\n"
                                                                  << actual.linear();
    EXPECT_LT((actual.translation() - p).cwiseAbs().maxCoeff(), 1e-14)
        << what << ": " << actual.translation().transpose();
}

std::string buildError(const ModelSpec& spec) {
    return thrownMessage<std::invalid_argument>([&] { Model::build(spec); });
}

// A valid chain: ground -pin-> upper -pin-> lower, with a marker on lower.
ModelSpec chain() {
    ModelSpec spec;
    spec.name = "chain";
    spec.sourceFile = "chain.osim";
    spec.bodies = {body("upper", 2.0), body("lower", 1.0)};
    spec.bodies[0].line = 11;
    spec.bodies[1].line = 22;
    spec.joints.push_back(
        joint("shoulder", JointType::Pin, "ground", "upper", {coord("q1", true, 0.1)}));
    spec.joints.push_back(
        joint("elbow", JointType::Pin, "upper", "lower", {coord("q2", true, -0.2)}));
    spec.joints[1].parentFrame.translation = Eigen::Vector3d(0, -0.5, 0);
    spec.joints[0].line = 33;
    spec.joints[1].line = 44;
    spec.joints[1].coordinates[0].rangeMin = -2.0;
    spec.joints[1].coordinates[0].rangeMax = 0.5;
    MarkerSpec mk;
    mk.name = "tip";
    mk.body = "lower";
    mk.location = Eigen::Vector3d(0, -0.4, 0);
    spec.markers.push_back(mk);
    return spec;
}

}  // namespace

TEST(ModelJoints, PinRotatesAboutZ) {
    expectPose(singleJointPose(joint("j", JointType::Pin, "ground", "b", {coord("a")}),
                               Eigen::VectorXd::Constant(1, 0.7)),
               rot(Z, 0.7), Eigen::Vector3d::Zero(), "pin");
}

TEST(ModelJoints, SliderTranslatesAlongX) {
    expectPose(singleJointPose(joint("j", JointType::Slider, "ground", "b", {coord("x", false)}),
                               Eigen::VectorXd::Constant(1, -0.3)),
               Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.3, 0, 0), "slider");
}

TEST(ModelJoints, UniversalGimbalBallFreePlanar) {
    const double a = 0.4, b = -0.9, c = 1.3;
    expectPose(
        singleJointPose(joint("j", JointType::Universal, "ground", "b", {coord("a"), coord("b")}),
                        Eigen::Vector2d(a, b)),
        rot(X, a) * rot(Y, b), Eigen::Vector3d::Zero(), "universal");
    expectPose(singleJointPose(joint("j", JointType::Gimbal, "ground", "b",
                                     {coord("a"), coord("b"), coord("c")}),
                               Eigen::Vector3d(a, b, c)),
               rot(X, a) * rot(Y, b) * rot(Z, c), Eigen::Vector3d::Zero(), "gimbal");
    expectPose(singleJointPose(
                   joint("j", JointType::Ball, "ground", "b", {coord("a"), coord("b"), coord("c")}),
                   Eigen::Vector3d(a, b, c)),
               rot(X, a) * rot(Y, b) * rot(Z, c), Eigen::Vector3d::Zero(), "ball");
    Eigen::VectorXd q6(6);
    q6 << a, b, c, 0.1, -0.2, 0.3;
    expectPose(singleJointPose(joint("j", JointType::Free, "ground", "b",
                                     {coord("a"), coord("b"), coord("c"), coord("x", false),
                                      coord("y", false), coord("z", false)}),
                               q6),
               rot(X, a) * rot(Y, b) * rot(Z, c), Eigen::Vector3d(0.1, -0.2, 0.3), "free");
    expectPose(singleJointPose(joint("j", JointType::Planar, "ground", "b",
                                     {coord("rz"), coord("tx", false), coord("ty", false)}),
                               Eigen::Vector3d(a, 0.25, -0.75)),
               rot(Z, a), Eigen::Vector3d(0.25, -0.75, 0), "planar");
}

TEST(ModelJoints, SpeedsOfBallFreeAndGimbalJoints) {
    // Ball and Free (as in OpenSim, Simbody's mobilizers): u is the angular velocity (and the
    // linear velocity of the child origin) in the parent frame, so the frame Jacobian is the
    // identity at any pose. Gimbal: u = q̇ of the X-Y-Z angles.
    const double a = 0.4, b = -0.9, c = 1.3;
    auto frameJacobian = [](JointSpec j, const Eigen::VectorXd& q) {
        ModelSpec spec;
        spec.name = "single";
        spec.bodies.push_back(body("b"));
        spec.joints.push_back(std::move(j));
        ModelPtr m = Model::build(spec);
        Data d(*m);
        setPosition(*m, d, q);
        Eigen::MatrixXd J;
        calcFrameJacobian(*m, d, 1, J);
        return J;
    };
    Eigen::MatrixXd J = frameJacobian(
        joint("j", JointType::Ball, "ground", "b", {coord("a"), coord("b"), coord("c")}),
        Eigen::Vector3d(a, b, c));
    EXPECT_LT((J.topRows<3>() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14) << J;
    EXPECT_LT(J.bottomRows<3>().cwiseAbs().maxCoeff(), 1e-14) << J;
    Eigen::VectorXd q6(6);
    q6 << a, b, c, 0.1, -0.2, 0.3;
    J = frameJacobian(joint("j", JointType::Free, "ground", "b",
                            {coord("a"), coord("b"), coord("c"), coord("x", false),
                             coord("y", false), coord("z", false)}),
                      q6);
    EXPECT_LT((J - Eigen::MatrixXd::Identity(6, 6)).cwiseAbs().maxCoeff(), 1e-14) << J;
    J = frameJacobian(
        joint("j", JointType::Gimbal, "ground", "b", {coord("a"), coord("b"), coord("c")}),
        Eigen::Vector3d(a, b, c));
    Eigen::Matrix3d Jw;
    Jw << X, rot(X, a) * Y, rot(X, a) * rot(Y, b) * Z;
    EXPECT_LT((J.topRows<3>() - Jw).cwiseAbs().maxCoeff(), 1e-14) << J;
}

TEST(ModelJoints, BallAndFreeCoordinatesSitAtTheirOwnStateSlots) {
    // Simbody reserves 4 q for a Ball and 7 for a Free mobilizer even with Euler angles; the
    // coordinates after them must still drive their own joints.
    ModelSpec spec;
    spec.name = "gaps";
    spec.bodies = {body("a"), body("b"), body("c")};
    spec.joints.push_back(joint("free", JointType::Free, "ground", "a",
                                {coord("r1"), coord("r2"), coord("r3"), coord("tx", false),
                                 coord("ty", false), coord("tz", false)}));
    spec.joints.push_back(
        joint("ball", JointType::Ball, "a", "b", {coord("b1"), coord("b2"), coord("b3")}));
    spec.joints.push_back(joint("pin", JointType::Pin, "b", "c", {coord("p", true, 0.3)}));
    ModelPtr m = Model::build(spec);
    ASSERT_EQ(m->nq(), 10);
    ASSERT_EQ(m->nu(), 10);
    Data d(*m);
    EXPECT_LT((calcBodyTransform(*m, d, 3).linear() - rot(Z, 0.3)).norm(), 1e-15);  // default q
    Eigen::VectorXd q(10);
    q << 0.1, 0.2, 0.3, 1.0, 2.0, 3.0, -0.4, 0.5, -0.6, 0.7;
    setPosition(*m, d, q);
    const Eigen::Matrix3d Ra = rot(X, 0.1) * rot(Y, 0.2) * rot(Z, 0.3);
    const Eigen::Matrix3d Rb = Ra * rot(X, -0.4) * rot(Y, 0.5) * rot(Z, -0.6);
    expectPose(calcBodyTransform(*m, d, 1), Ra, Eigen::Vector3d(1, 2, 3), "free");
    expectPose(calcBodyTransform(*m, d, 2), Rb, Eigen::Vector3d(1, 2, 3), "ball");
    expectPose(calcBodyTransform(*m, d, 3), Rb * rot(Z, 0.7), Eigen::Vector3d(1, 2, 3), "pin");
}

TEST(ModelJoints, CustomJointFollowsItsTransformAxes) {
    // Rotation about a tilted axis by 2 q, then translations x = q^2 - 1 (polynomial), y = 0.1.
    JointSpec j = joint("j", JointType::Custom, "ground", "b", {coord("q")});
    const Eigen::Vector3d tilted = Eigen::Vector3d(1, 1, 0).normalized();
    const Eigen::Vector3d second = Eigen::Vector3d(-1, 1, 0).normalized();
    j.spatialTransform[0] = {{"q"}, tilted, FunctionSpec::linear(2.0)};
    j.spatialTransform[1] = {{}, second, FunctionSpec::constant(0.0)};
    j.spatialTransform[2] = {{}, Z, FunctionSpec::constant(0.0)};
    j.spatialTransform[3] = {{"q"}, X, FunctionSpec::polynomial({1.0, 0.0, -1.0})};
    j.spatialTransform[4] = {{}, Y, FunctionSpec::constant(0.1)};
    j.spatialTransform[5] = {{}, Z, FunctionSpec::constant(0.0)};
    const double q = 0.6;
    expectPose(singleJointPose(j, Eigen::VectorXd::Constant(1, q)), rot(tilted, 2 * q),
               Eigen::Vector3d(q * q - 1, 0.1, 0), "custom");
}

TEST(ModelJoints, FrameOffsetsComposeAsParentOffsetJointChildOffsetInverse) {
    // X_GB = X_PF * X_FM(q) * X_BM^-1 with F on ground and M on the body.
    JointSpec j = joint("j", JointType::Pin, "ground", "b", {coord("a")});
    j.parentFrame.translation = Eigen::Vector3d(0.1, 0.2, 0.3);
    j.parentFrame.orientation = Eigen::Vector3d(0.3, 0, 0);
    j.childFrame.translation = Eigen::Vector3d(0, 0.5, 0);
    j.childFrame.orientation = Eigen::Vector3d(0, 0, -0.2);
    const double q = 0.45;
    const Eigen::Matrix3d RPF = rot(X, 0.3), RBM = rot(Z, -0.2);
    const Eigen::Matrix3d R = RPF * rot(Z, q) * RBM.transpose();
    const Eigen::Vector3d p = Eigen::Vector3d(0.1, 0.2, 0.3) - R * Eigen::Vector3d(0, 0.5, 0);
    expectPose(singleJointPose(j, Eigen::VectorXd::Constant(1, q)), R, p, "offsets");
}

TEST(ModelJoints, JointWithGroundAsChildIsReversedKeepingTheCoordinateMeaning) {
    // The joint says parent = b (frame F at (0, 0.5, 0) in b), child = ground (frame M at the
    // origin): X_bF * Rz(q) = X_bG, hence X_Gb = Rz(-q) * Translate(-(0, 0.5, 0)).
    JointSpec j = joint("j", JointType::Pin, "b", "ground", {coord("a")});
    j.parentFrame.translation = Eigen::Vector3d(0, 0.5, 0);
    const double q = 0.35;
    expectPose(singleJointPose(j, Eigen::VectorXd::Constant(1, q)), rot(Z, -q),
               Eigen::Vector3d(-0.5 * std::sin(q), -0.5 * std::cos(q), 0), "reversed");
}

TEST(Model, ChainPoseMarkersAndDefaults) {
    ModelPtr m = Model::build(chain());
    EXPECT_EQ(m->nq(), 2);
    EXPECT_EQ(m->nu(), 2);
    EXPECT_EQ(m->numBodies(), 3);
    EXPECT_EQ(m->numMarkers(), 1);
    EXPECT_DOUBLE_EQ(m->totalMass(), 3.0);
    EXPECT_EQ(m->bodyNames(), (std::vector<std::string>{"ground", "upper", "lower"}));
    EXPECT_EQ(m->coordinateNames(), (std::vector<std::string>{"q1", "q2"}));
    EXPECT_EQ(m->jointNames(), (std::vector<std::string>{"shoulder", "elbow"}));
    EXPECT_EQ(m->defaultQ(), Eigen::Vector2d(0.1, -0.2));
    EXPECT_EQ(m->rangeMin()[1], -2.0);
    EXPECT_EQ(m->rangeMax()[1], 0.5);
    EXPECT_EQ(m->markerBody(0), 2);
    EXPECT_EQ(m->bodyMass(0), 0.0);
    EXPECT_EQ(m->bodyMass(1), 2.0);
    EXPECT_EQ(m->bodyMassCenter(2), Eigen::Vector3d(0.01, -0.2, 0.03));

    // A fresh Data is at the default pose; the marker is at the tip of a 0.5 + 0.4 chain.
    Data d(*m);
    EXPECT_EQ(d.q, m->defaultQ());
    const double q1 = 0.3, q2 = -1.1;
    setPosition(*m, d, Eigen::Vector2d(q1, q2));
    computeMarkerPositions(*m, d);
    const Eigen::Vector3d elbow(0.5 * std::sin(q1), -0.5 * std::cos(q1), 0);
    const Eigen::Vector3d tip =
        elbow + Eigen::Vector3d(0.4 * std::sin(q1 + q2), -0.4 * std::cos(q1 + q2), 0);
    EXPECT_LT((d.markers.row(0).transpose() - tip).norm(), 1e-15);
    const std::string s = m->summary();
    EXPECT_CONTAINS(s, "'chain'");
    EXPECT_CONTAINS(s, "q1 q2");
}

TEST(Model, CoordinateIndicesFollowTheMotionWhateverTheJointOrder) {
    // Joints listed child-first: the builder must attach them in tree order, and every
    // coordinate index must still drive its own joint.
    ModelSpec spec = chain();
    std::swap(spec.joints[0], spec.joints[1]);
    ModelPtr m = Model::build(spec);
    Data d(*m);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
    q[m->coordinateIndex("q2")] = 0.8;  // only the elbow moves
    setPosition(*m, d, q);
    EXPECT_LT(
        (calcBodyTransform(*m, d, m->bodyIndex("upper")).linear() - Eigen::Matrix3d::Identity())
            .norm(),
        1e-15);
    EXPECT_LT((calcBodyTransform(*m, d, m->bodyIndex("lower")).linear() - rot(Z, 0.8)).norm(),
              1e-15);
    EXPECT_EQ(m->defaultQ()[m->coordinateIndex("q1")], 0.1);
    EXPECT_EQ(m->defaultQ()[m->coordinateIndex("q2")], -0.2);
}

TEST(Model, LookupsThrowOutOfRangeNamingTheMissingName) {
    ModelPtr m = Model::build(chain());
    EXPECT_EQ(m->coordinateIndex("q2"), 1);
    EXPECT_EQ(m->bodyIndex("ground"), 0);
    EXPECT_EQ(m->bodyIndex("lower"), 2);
    EXPECT_EQ(m->markerIndex("tip"), 0);
    const std::string c = thrownMessage<std::out_of_range>([&] { m->coordinateIndex("knee"); });
    EXPECT_CONTAINS(c, "no coordinate named 'knee'");
    EXPECT_CONTAINS(c, "q1, q2");
    EXPECT_CONTAINS(thrownMessage<std::out_of_range>([&] { m->bodyIndex("femur"); }),
                    "no body named 'femur'");
    EXPECT_CONTAINS(thrownMessage<std::out_of_range>([&] { m->markerIndex("LASI"); }),
                    "no marker named 'LASI'");
    EXPECT_THROW(m->bodyMass(3), std::out_of_range);
    EXPECT_THROW(m->bodyMassCenter(-1), std::out_of_range);
    EXPECT_THROW(m->mobilizedBody(7), std::out_of_range);
}

TEST(Model, SetPositionRejectsWrongSizeNamingQAndTheExpectedSize) {
    ModelPtr m = Model::build(chain());
    Data d(*m);
    const std::string msg =
        thrownMessage<std::invalid_argument>([&] { setPosition(*m, d, Eigen::VectorXd::Zero(5)); });
    EXPECT_CONTAINS(msg, "q has size 5");
    EXPECT_CONTAINS(msg, "expects 2");
}

TEST(ModelBuildErrors, MassProperties) {
    ModelSpec s = chain();
    s.bodies[1].mass = std::nan("");
    std::string e = buildError(s);
    EXPECT_CONTAINS(e, "chain.osim:22");
    EXPECT_CONTAINS(e, "body 'lower' has mass nan");
    s = chain();
    s.bodies[1].mass = -1.0;
    EXPECT_CONTAINS(buildError(s), "body 'lower' has mass -1");
    s = chain();
    s.bodies[0].inertia << 1.0, 1.0, -0.5, 0, 0, 0;
    e = buildError(s);
    EXPECT_CONTAINS(e, "chain.osim:11: body 'upper'");
    EXPECT_CONTAINS(e, "not positive semi-definite");
    s = chain();
    s.bodies[0].inertia << 0.1, 0.1, 0.3, 0, 0, 0;
    EXPECT_CONTAINS(buildError(s), "triangle inequality");
    s = chain();
    s.bodies[0].massCenter.x() = INFINITY;
    EXPECT_CONTAINS(buildError(s), "non-finite mass_center");
    s = chain();
    s.bodies[1].mass = 0;
    EXPECT_CONTAINS(buildError(s), "massless but has a non-zero inertia");
    // Zero mass and inertia (a massless frame) is allowed; so is a point mass.
    s = chain();
    s.bodies[1].mass = 0;
    s.bodies[1].inertia.setZero();
    EXPECT_NO_THROW(Model::build(s));
    s = chain();
    s.bodies[1].inertia.setZero();
    EXPECT_NO_THROW(Model::build(s));
}

TEST(ModelBuildErrors, NamesAndReferences) {
    ModelSpec s = chain();
    s.bodies[1].name = "upper";
    s.joints[1].childFrame.body = "upper";
    EXPECT_CONTAINS(buildError(s), "chain.osim:22: duplicate body name 'upper'");
    s = chain();
    s.joints[1].name = "shoulder";
    EXPECT_CONTAINS(buildError(s), "chain.osim:44: duplicate joint name 'shoulder'");
    s = chain();
    s.joints[1].coordinates[0].name = "q1";
    EXPECT_CONTAINS(buildError(s), "duplicate coordinate name 'q1'");
    s = chain();
    s.joints[1].parentFrame.body = "humerus";
    std::string e = buildError(s);
    EXPECT_CONTAINS(e, "chain.osim:44");
    EXPECT_CONTAINS(e, "joint 'elbow' parent frame refers to body 'humerus'");
    s = chain();
    s.joints[1].parentFrame.body = "lower";
    EXPECT_CONTAINS(buildError(s), "connects body 'lower' to itself");
    s = chain();
    s.markers[0].body = "hand";
    EXPECT_CONTAINS(buildError(s), "marker 'tip' refers to body 'hand'");
    s = chain();
    s.markers.push_back(s.markers[0]);
    EXPECT_CONTAINS(buildError(s), "duplicate marker name 'tip'");
}

TEST(ModelBuildErrors, Topology) {
    ModelSpec s = chain();
    s.joints.pop_back();
    EXPECT_CONTAINS(buildError(s), "chain.osim:22: body 'lower' is not connected to ground");
    s = chain();
    s.joints.push_back(joint("loop", JointType::Pin, "ground", "lower", {coord("q3")}));
    EXPECT_CONTAINS(buildError(s), "joint 'loop' closes a kinematic loop");
}

TEST(ModelBuildErrors, JointCoordinates) {
    ModelSpec s = chain();
    s.joints[1].coordinates.push_back(coord("extra"));
    EXPECT_CONTAINS(buildError(s), "joint 'elbow' has 2 coordinates; this joint type needs 1");
    s = chain();
    s.joints[1].coordinates[0].rangeMin = 1.0;
    EXPECT_CONTAINS(buildError(s), "coordinate 'q2' has range [1, 0.5]");
    s = chain();
    s.joints[1].coordinates[0].defaultValue = std::nan("");
    EXPECT_CONTAINS(buildError(s), "coordinate 'q2' has a non-finite default");

    // Custom joints: axes must use the joint's own coordinates and not be collinear.
    JointSpec c = joint("knee", JointType::Custom, "upper", "lower", {coord("q2")});
    c.line = 44;
    c.spatialTransform[0] = {{"q2"}, Z, FunctionSpec::linear(1.0)};
    c.spatialTransform[1] = {{}, X, FunctionSpec::constant(0)};
    c.spatialTransform[2] = {{}, Y, FunctionSpec::constant(0)};
    c.spatialTransform[3] = {{}, X, FunctionSpec::constant(0)};
    c.spatialTransform[4] = {{}, Y, FunctionSpec::constant(0)};
    c.spatialTransform[5] = {{}, Z, FunctionSpec::constant(0)};
    s = chain();
    s.joints[1] = c;
    EXPECT_NO_THROW(Model::build(s));
    s.joints[1].spatialTransform[4].coordinates = {"ghost"};
    s.joints[1].spatialTransform[4].function = FunctionSpec::linear(1.0);
    std::string e = buildError(s);
    EXPECT_CONTAINS(e, "chain.osim:44");
    EXPECT_CONTAINS(
        e,
        "joint 'knee' transform axis 4 uses coordinate 'ghost', which the joint does not define");
    s.joints[1] = c;
    s.joints[1].spatialTransform[2].axis = Eigen::Vector3d(0, 0, 2);  // collinear with axis 0
    EXPECT_CONTAINS(buildError(s), "joint 'knee' has collinear rotation axes");
    s.joints[1] = c;
    s.joints[1].spatialTransform[3].function = FunctionSpec::simmSpline({0, 1}, {0});
    EXPECT_CONTAINS(buildError(s), "transform axis 3");
}

TEST(ModelBuildErrors, Couplers) {
    ModelSpec s = chain();
    CouplerSpec c;
    c.name = "couple";
    c.line = 55;
    c.dependentCoordinate = "q2";
    c.independentCoordinates = {"q7"};
    c.function = FunctionSpec::linear(0.5);
    s.couplers.push_back(c);
    EXPECT_CONTAINS(
        buildError(s),
        "chain.osim:55: CoordinateCouplerConstraint 'couple' refers to coordinate 'q7'");
    s.couplers[0].independentCoordinates = {"q1"};
    EXPECT_NO_THROW(Model::build(s));
}
