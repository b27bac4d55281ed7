// Tests of lockCoordinates (model.hpp, lock_coordinates.cpp): the 19-DoF gait2392 balance model
// (hip rotation and mtp locked) against the 23-DoF model with those coordinates held at the
// same values: identical body poses, mass center, and a mass matrix equal to the sub-block.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "../test_support.hpp"
#include "neuromech/multibody/dynamics.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

const std::vector<std::string> kLocked = {"hip_rotation_r", "hip_rotation_l", "mtp_angle_r",
                                          "mtp_angle_l"};

// Indices in the full model of the reduced model's coordinates (matched by name).
std::vector<int> fullIndices(const Model& full, const Model& reduced) {
    std::vector<int> idx;
    for (const std::string& n : reduced.coordinateNames()) idx.push_back(full.coordinateIndex(n));
    return idx;
}

// Compares the reduced model at qr with the full model at the matching pose in which the locked
// coordinates take `lockedValues`: body transforms, mass center, M sub-block, gravity.
void expectSameMechanics(const Model& full, const Model& reduced, const Eigen::VectorXd& qr,
                         const std::vector<std::string>& locked,
                         const std::vector<double>& lockedValues) {
    const std::vector<int> idx = fullIndices(full, reduced);
    Eigen::VectorXd qf = full.defaultQ();
    for (size_t i = 0; i < idx.size(); ++i) qf[idx[i]] = qr[i];
    for (size_t i = 0; i < locked.size(); ++i)
        qf[full.coordinateIndex(locked[i])] = lockedValues[i];
    Data df(full), dr(reduced);
    setPosition(full, df, qf);
    setPosition(reduced, dr, qr);
    ASSERT_EQ(full.bodyNames(), reduced.bodyNames());
    for (int b = 1; b < full.numBodies(); ++b) {
        const Eigen::Isometry3d Xf = calcBodyTransform(full, df, b),
                                Xr = calcBodyTransform(reduced, dr, b);
        EXPECT_LT((Xf.translation() - Xr.translation()).cwiseAbs().maxCoeff(), 1e-12)
            << full.bodyNames()[b];
        EXPECT_LT((Xf.linear() - Xr.linear()).cwiseAbs().maxCoeff(), 1e-12) << full.bodyNames()[b];
    }
    computeCenterOfMass(full, df);
    computeCenterOfMass(reduced, dr);
    EXPECT_LT((df.com - dr.com).cwiseAbs().maxCoeff(), 1e-12);
    computeMassMatrix(full, df);
    computeMassMatrix(reduced, dr);
    computeGravity(full, df);
    computeGravity(reduced, dr);
    const int n = reduced.nu();
    Eigen::MatrixXd sub(n, n);
    Eigen::VectorXd gsub(n);
    Eigen::MatrixXd Jsub(3, n);
    for (int i = 0; i < n; ++i) {
        gsub[i] = df.gravity[idx[i]];
        Jsub.col(i) = df.comJacobian.col(idx[i]);
        for (int j = 0; j < n; ++j) sub(i, j) = df.M(idx[i], idx[j]);
    }
    EXPECT_LT((dr.M - sub).cwiseAbs().maxCoeff(), 1e-12 * sub.cwiseAbs().maxCoeff());
    EXPECT_LT((dr.gravity - gsub).cwiseAbs().maxCoeff(), 1e-12 * gsub.cwiseAbs().maxCoeff());
    EXPECT_LT((dr.comJacobian - Jsub).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace

TEST(LockCoordinates, Gait2392BalanceModelHas19DofsInTheOriginalOrder) {
    NM_REQUIRE_SPEC(spec, kGait2392);
    NM_REQUIRE_MODEL(full, kGait2392);
    ModelPtr red = Model::build(lockCoordinates(*spec, kLocked, {0, 0, 0, 0}));
    EXPECT_EQ(red->nq(), 19);
    EXPECT_EQ(red->nu(), 19);
    std::vector<std::string> expected;
    for (const std::string& n : full->coordinateNames())
        if (std::find(kLocked.begin(), kLocked.end(), n) == kLocked.end()) expected.push_back(n);
    EXPECT_EQ(red->coordinateNames(), expected);
    EXPECT_DOUBLE_EQ(red->totalMass(), full->totalMass());
    for (const std::string& n : kLocked) EXPECT_THROW(red->coordinateIndex(n), std::out_of_range);
    // The mtp joints, which lose their only coordinate, become welds.
    const ModelSpec& rs = red->spec();
    for (const JointSpec& j : rs.joints)
        if (j.name == "mtp_r" || j.name == "mtp_l") EXPECT_EQ(j.type, JointType::Weld) << j.name;
}

TEST(LockCoordinates, Gait2392BalanceModelMatchesTheFullModelAtZeroLockedAngles) {
    NM_REQUIRE_SPEC(spec, kGait2392);
    NM_REQUIRE_MODEL(full, kGait2392);
    ModelPtr red = Model::build(lockCoordinates(*spec, kLocked, {0, 0, 0, 0}));
    std::mt19937 rng(19);
    for (int t = 0; t < 4; ++t)
        expectSameMechanics(*full, *red, randomPose(*red, rng), kLocked, {0, 0, 0, 0});
}

TEST(LockCoordinates, NonZeroLockedValuesFreezeThePoseThere) {
    // knee_angle_r alone in its joint (the weld path, through the knee's spline translations),
    // hip_rotation_r in a 3-coordinate CustomJoint (the constant-function path).
    NM_REQUIRE_SPEC(spec, kGait2392);
    NM_REQUIRE_MODEL(full, kGait2392);
    const std::vector<std::string> names = {"knee_angle_r", "hip_rotation_r", "mtp_angle_l"};
    const std::vector<double> values = {-0.7, 0.3, 0.25};
    ModelPtr red = Model::build(lockCoordinates(*spec, names, values));
    EXPECT_EQ(red->nq(), 20);
    std::mt19937 rng(20);
    for (int t = 0; t < 3; ++t)
        expectSameMechanics(*full, *red, randomPose(*red, rng), names, values);
}

TEST(LockCoordinates, DefaultValuesAreUsedWhenNoValuesAreGiven) {
    NM_REQUIRE_SPEC(spec, kGait2392);
    NM_REQUIRE_MODEL(full, kGait2392);
    ModelSpec edited = *spec;
    edited.findCoordinate("mtp_angle_r")->defaultValue = 0.4;
    ModelPtr fullEdited = Model::build(edited);
    ModelPtr red = Model::build(lockCoordinates(edited, {"mtp_angle_r"}));
    std::mt19937 rng(21);
    expectSameMechanics(*fullEdited, *red, randomPose(*red, rng), {"mtp_angle_r"}, {0.4});
}

TEST(LockCoordinates, BadRequestsThrow) {
    NM_REQUIRE_SPEC(spec, kGait2392);
    EXPECT_CONTAINS(
        thrownMessage<std::out_of_range>([&] { lockCoordinates(*spec, {"hip_twist_r"}); }),
        "no coordinate named 'hip_twist_r'");
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>(
                        [&] { lockCoordinates(*spec, {"mtp_angle_r", "mtp_angle_l"}, {0.0}); }),
                    "2 coordinate names but 1 values");
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>(
                        [&] { lockCoordinates(*spec, {"mtp_angle_r"}, {std::nan("")}); }),
                    "value for 'mtp_angle_r' is not finite");
    // A coordinate that takes part in a coupler constraint cannot be locked alone.
    ModelSpec coupled = *spec;
    CouplerSpec c;
    c.name = "knee_couple";
    c.dependentCoordinate = "knee_angle_l";
    c.independentCoordinates = {"knee_angle_r"};
    c.function = FunctionSpec::linear(1.0);
    coupled.couplers.push_back(c);
    EXPECT_CONTAINS(
        thrownMessage<std::invalid_argument>([&] { lockCoordinates(coupled, {"knee_angle_r"}); }),
        "takes part in constraint 'knee_couple'");
}
