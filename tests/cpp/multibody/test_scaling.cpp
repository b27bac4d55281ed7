// Tests of scaleModel (scaling.hpp): every scaled field of the spec against the factors, and the
// physics of uniform scaling: with lengths x s and masses x k, positions scale by s, the mass
// matrix by k s^2 and gravity by k s (in coordinates where translations are also scaled).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "../test_support.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/scaling.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

const JointSpec& jointNamed(const ModelSpec& s, const std::string& name) {
    for (const JointSpec& j : s.joints)
        if (j.name == name) return j;
    throw std::logic_error("test: no joint " + name);
}

std::string scaleError(const ModelSpec& s, const ScaleFactors& f) {
    return thrownMessage<std::invalid_argument>([&] { scaleModel(s, f); });
}

}  // namespace

TEST(Scaling, ScalesEveryFieldWithItsBodysFactors) {
    NM_REQUIRE_SPEC(spec, kGait10dof);
    ScaleFactors f;
    f.length = 1.1;
    f.mass = 0.9;
    f.bodyLength = {{"femur_r", 1.2}};
    f.bodyMass = {{"torso", 1.5}};
    const ModelSpec out = scaleModel(*spec, f);
    auto L = [&](const std::string& b) {
        return b == "ground" ? 1.0 : (b == "femur_r" ? 1.1 * 1.2 : 1.1);
    };
    auto K = [&](const std::string& b) { return b == "torso" ? 0.9 * 1.5 : 0.9; };

    ASSERT_EQ(out.bodies.size(), spec->bodies.size());
    double total = 0;
    for (size_t i = 0; i < spec->bodies.size(); ++i) {
        const BodySpec &a = spec->bodies[i], &b = out.bodies[i];
        const double l = L(a.name), k = K(a.name);
        EXPECT_DOUBLE_EQ(b.mass, k * a.mass) << a.name;
        EXPECT_LT((b.massCenter - l * a.massCenter).cwiseAbs().maxCoeff(), 1e-15) << a.name;
        EXPECT_LT((b.inertia - k * l * l * a.inertia).cwiseAbs().maxCoeff(), 1e-15) << a.name;
        total += b.mass;
    }
    EXPECT_NEAR(Model::build(out)->totalMass(), total, 1e-12);
    const double torso = spec->bodies[spec->findBody("torso")].mass;
    EXPECT_NEAR(total, 0.9 * Model::build(*spec)->totalMass() + 0.9 * 0.5 * torso, 1e-9);

    for (size_t i = 0; i < spec->joints.size(); ++i) {
        const JointSpec &a = spec->joints[i], &b = out.joints[i];
        EXPECT_LT(
            (b.parentFrame.translation - L(a.parentFrame.body) * a.parentFrame.translation).norm(),
            1e-15)
            << a.name;
        EXPECT_LT(
            (b.childFrame.translation - L(a.childFrame.body) * a.childFrame.translation).norm(),
            1e-15)
            << a.name;
        EXPECT_EQ(b.parentFrame.orientation, a.parentFrame.orientation);  // angles do not scale
    }
    // The knee translations are functions in the femur's frame: they scale with the femur.
    const JointSpec &k0 = jointNamed(*spec, "knee_r"), &k1 = jointNamed(out, "knee_r");
    ASSERT_EQ(k1.spatialTransform[3].function.type, FunctionSpec::Type::Multiplier);
    EXPECT_NEAR(k1.spatialTransform[3].function.scale,
                1.1 * 1.2 * k0.spatialTransform[3].function.scale, 1e-15);
    const Function1D ty0(k0.spatialTransform[4].function), ty1(k1.spatialTransform[4].function);
    for (double q : {-1.5, -0.5, 0.0, 0.1})
        EXPECT_NEAR(ty1.value(q), 1.1 * 1.2 * ty0.value(q), 1e-15);
    // The left knee scales with the uniform factor only; rotations are untouched.
    EXPECT_NEAR(jointNamed(out, "knee_l").spatialTransform[3].function.scale,
                1.1 * jointNamed(*spec, "knee_l").spatialTransform[3].function.scale, 1e-15);
    EXPECT_EQ(k1.spatialTransform[0].function.slope, 1.0);

    ASSERT_EQ(out.markers.size(), spec->markers.size());
    for (size_t i = 0; i < spec->markers.size(); ++i)
        EXPECT_LT(
            (out.markers[i].location - L(spec->markers[i].body) * spec->markers[i].location).norm(),
            1e-15)
            << spec->markers[i].name;
    // The pelvis height translates with the (scaled) default of pelvis_ty; its axis is a degree
    // of freedom in meters and keeps its identity function.
    EXPECT_NEAR(out.findCoordinate("pelvis_ty")->defaultValue,
                1.1 * spec->findCoordinate("pelvis_ty")->defaultValue, 1e-15);
    EXPECT_EQ(jointNamed(out, "ground_pelvis").spatialTransform[4].function.slope, 1.0);
}

TEST(Scaling, TranslationalDegreesOfFreedomKeepMetersOtherTranslationsScale) {
    // ground -pin-> a -custom-> b; b slides along x of a's frame by the coordinate itself and
    // sits 0.1 m up (constant). Scaling a by 2 doubles the constant, not the slide.
    ModelSpec s;
    s.name = "slide";
    for (const char* n : {"a", "b"}) {
        BodySpec b;
        b.name = n;
        b.mass = 1;
        b.inertia << 0.01, 0.01, 0.01, 0, 0, 0;
        s.bodies.push_back(b);
    }
    JointSpec pin;
    pin.name = "pin";
    pin.type = JointType::Pin;
    pin.parentFrame.body = "ground";
    pin.childFrame.body = "a";
    pin.coordinates.resize(1);
    pin.coordinates[0].name = "angle";
    JointSpec c;
    c.name = "slide";
    c.type = JointType::Custom;
    c.parentFrame.body = "a";
    c.childFrame.body = "b";
    c.coordinates.resize(1);
    c.coordinates[0].name = "x";
    c.coordinates[0].rotational = false;
    c.coordinates[0].defaultValue = 0.3;
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                          Z = Eigen::Vector3d::UnitZ();
    c.spatialTransform[0] = {{}, X, FunctionSpec::constant(0)};
    c.spatialTransform[1] = {{}, Y, FunctionSpec::constant(0)};
    c.spatialTransform[2] = {{}, Z, FunctionSpec::constant(0)};
    c.spatialTransform[3] = {{"x"}, X, FunctionSpec::linear(1.0, 0.0)};
    c.spatialTransform[4] = {{}, Y, FunctionSpec::constant(0.1)};
    c.spatialTransform[5] = {{"x"}, Z, FunctionSpec::linear(0.5, 0.0)};  // coupled: scales
    s.joints = {pin, c};
    ScaleFactors f;
    f.bodyLength = {{"a", 2.0}};
    const ModelSpec out = scaleModel(s, f);
    const JointSpec& j = out.joints[1];
    EXPECT_EQ(j.spatialTransform[3].function.slope, 1.0);
    EXPECT_EQ(j.spatialTransform[4].function.value, 0.2);
    EXPECT_EQ(j.spatialTransform[5].function.slope, 1.0);
    EXPECT_EQ(j.coordinates[0].defaultValue, 0.3);  // b's factor is 1

    ModelPtr m = Model::build(out);
    Data d(*m);
    setPosition(*m, d, Eigen::Vector2d(0.0, 0.25));
    EXPECT_LT((calcBodyTransform(*m, d, 2).translation() - Eigen::Vector3d(0.25, 0.2, 0.25)).norm(),
              1e-15);
}

class UniformScaling : public ::testing::TestWithParam<const char*> {};

TEST_P(UniformScaling, ScalesPositionsMassMatrixAndGravity) {
    NM_REQUIRE_SPEC(spec, GetParam());
    const double s = 1.15, k = 0.8;
    ScaleFactors f;
    f.length = s;
    f.mass = k;
    ModelPtr m0 = Model::build(*spec), m1 = Model::build(scaleModel(*spec, f));
    ASSERT_EQ(m0->coordinateNames(), m1->coordinateNames());
    EXPECT_NEAR(m1->totalMass(), k * m0->totalMass(), 1e-12);
    Data d0(*m0), d1(*m1);
    // Translational coordinates are meters in both models: the scaled pose has them x s.
    Eigen::VectorXd D = Eigen::VectorXd::Ones(m0->nq());
    for (int i = 0; i < m0->nq(); ++i)
        if (!m0->coordinateIsRotational()[i]) D[i] = 1.0 / s;
    std::mt19937 rng(11);
    for (int t = 0; t < 3; ++t) {
        const Eigen::VectorXd q = randomPose(*m0, rng);
        const Eigen::VectorXd q1 = q.cwiseQuotient(D);
        setPosition(*m0, d0, q);
        setPosition(*m1, d1, q1);
        for (int b = 1; b < m0->numBodies(); ++b) {
            const Eigen::Isometry3d X0 = calcBodyTransform(*m0, d0, b),
                                    X1 = calcBodyTransform(*m1, d1, b);
            EXPECT_LT((X1.translation() - s * X0.translation()).norm(), 1e-14)
                << m0->bodyNames()[b];
            EXPECT_LT((X1.linear() - X0.linear()).norm(), 1e-14) << m0->bodyNames()[b];
        }
        computeCenterOfMass(*m0, d0);
        computeCenterOfMass(*m1, d1);
        EXPECT_LT((d1.com - s * d0.com).norm(), 1e-14);
        computeMarkerPositions(*m0, d0);
        computeMarkerPositions(*m1, d1);
        if (m0->numMarkers() > 0)
            EXPECT_LT((d1.markers - s * d0.markers).cwiseAbs().maxCoeff(), 1e-14);
        // J1 = s J0 D, so M1 = k s^2 D M0 D and g1 = k s D g0.
        computeMassMatrix(*m0, d0);
        computeMassMatrix(*m1, d1);
        const Eigen::MatrixXd M1 = k * s * s * D.asDiagonal() * d0.M * D.asDiagonal();
        EXPECT_LT((d1.M - M1).cwiseAbs().maxCoeff(), 1e-12 * M1.cwiseAbs().maxCoeff());
        computeGravity(*m0, d0);
        computeGravity(*m1, d1);
        const Eigen::VectorXd g1 = k * s * D.asDiagonal() * d0.gravity;
        EXPECT_LT((d1.gravity - g1).cwiseAbs().maxCoeff(), 1e-11 * g1.cwiseAbs().maxCoeff());
    }
}

INSTANTIATE_TEST_SUITE_P(ReferenceModels, UniformScaling, ::testing::Values(kGait2392, kGait10dof),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                             return std::string(info.param).find("2392") != std::string::npos
                                        ? std::string("gait2392")
                                        : std::string("gait10dof18musc");
                         });

TEST(Scaling, UnitFactorsLeaveTheSpecUnchanged) {
    NM_REQUIRE_SPEC(spec, kGait2392);
    const ModelSpec out = scaleModel(*spec, ScaleFactors{});
    for (size_t i = 0; i < spec->bodies.size(); ++i) {
        EXPECT_EQ(out.bodies[i].mass, spec->bodies[i].mass);
        EXPECT_EQ(out.bodies[i].massCenter, spec->bodies[i].massCenter);
        EXPECT_EQ(out.bodies[i].inertia, spec->bodies[i].inertia);
    }
    for (size_t i = 0; i < spec->joints.size(); ++i) {
        EXPECT_EQ(out.joints[i].parentFrame.translation, spec->joints[i].parentFrame.translation);
        for (int a = 3; a < 6; ++a)
            EXPECT_EQ(out.joints[i].spatialTransform[a].function.y,
                      spec->joints[i].spatialTransform[a].function.y);
    }
}

TEST(Scaling, InvalidFactorsThrowNamingTheFactor) {
    NM_REQUIRE_SPEC(spec, kGait2392);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (double bad : {0.0, -1.0, nan, std::numeric_limits<double>::infinity()}) {
        ScaleFactors f;
        f.length = bad;
        EXPECT_CONTAINS(scaleError(*spec, f), "uniform length scale factor is");
        f = ScaleFactors{};
        f.mass = bad;
        EXPECT_CONTAINS(scaleError(*spec, f), "uniform mass scale factor is");
        f = ScaleFactors{};
        f.bodyLength = {{"femur_r", bad}};
        EXPECT_CONTAINS(scaleError(*spec, f), "body 'femur_r' scale factor is");
        f = ScaleFactors{};
        f.bodyMass = {{"torso", bad}};
        EXPECT_CONTAINS(scaleError(*spec, f), "body 'torso' scale factor is");
    }
    ScaleFactors f;
    f.bodyLength = {{"humerus", 1.1}};
    EXPECT_CONTAINS(thrownMessage<std::out_of_range>([&] { scaleModel(*spec, f); }),
                    "body 'humerus', which is not in the model");
    f = ScaleFactors{};
    f.bodyMass = {{"femur", 1.1}};
    EXPECT_THROW(scaleModel(*spec, f), std::out_of_range);
}
