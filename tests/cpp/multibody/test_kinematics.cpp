// Tests of kinematics.hpp on the reference models gait2392 (23 DoF, CustomJoints with spline
// translations) and gait10dof18musc subject01 (10 DoF, PinJoints, 39 markers), at seeded random
// poses and speeds. Every Jacobian is checked against central finite differences of positions
// (q̇ = u for these models: Euler-angle and FunctionBased mobilizers), velocities against J u, and
// Jdot*u against the finite difference of J(q + h u) u.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "../test_support.hpp"
#include "neuromech/multibody/kinematics.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

constexpr int kPoses = 4;       // random poses per model and test
constexpr double kStep = 1e-6;  // finite-difference step for first derivatives
constexpr double kStepJdot = 1e-5;

// Stations to test: every body's mass center and a point offset from it, plus all markers.
struct Station {
    int body;
    Eigen::Vector3d p;
    std::string what;
};
std::vector<Station> stations(const Model& model) {
    std::vector<Station> out;
    for (int b = 1; b < model.numBodies(); ++b) {
        out.push_back({b, model.bodyMassCenter(b), model.bodyNames()[b] + " mass center"});
        out.push_back({b, model.bodyMassCenter(b) + Eigen::Vector3d(0.05, -0.1, 0.07),
                       model.bodyNames()[b] + " offset point"});
    }
    for (int k = 0; k < model.numMarkers(); ++k)
        out.push_back(
            {model.markerBody(k), model.markerLocation(k), "marker " + model.markerNames()[k]});
    return out;
}

Eigen::Vector3d stationAt(const Model& m, Data& d, const Eigen::VectorXd& q, const Station& s) {
    setPosition(m, d, q);
    return calcStationPosition(m, d, s.body, s.p);
}

// Rotation vector w such that exp([w]) = R.
Eigen::Vector3d rotationVector(const Eigen::Matrix3d& R) {
    const Eigen::AngleAxisd aa(R);
    return aa.angle() * aa.axis();
}

class Kinematics : public ::testing::TestWithParam<const char*> {};

TEST_P(Kinematics, StationJacobianMatchesFiniteDifferences) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model), probe(*model);
    std::mt19937 rng(12345);
    const auto sts = stations(*model);
    Eigen::MatrixXd J;
    for (int trial = 0; trial < kPoses; ++trial) {
        const Eigen::VectorXd q = randomPose(*model, rng);
        setPosition(*model, data, q);
        for (const Station& s : sts) {
            calcStationJacobian(*model, data, s.body, s.p, J);
            ASSERT_EQ(J.rows(), 3);
            ASSERT_EQ(J.cols(), model->nu());
            Eigen::MatrixXd Jfd(3, model->nu());
            for (int i = 0; i < model->nq(); ++i) {
                Eigen::VectorXd qp = q, qm = q;
                qp[i] += kStep;
                qm[i] -= kStep;
                Jfd.col(i) = (stationAt(*model, probe, qp, s) - stationAt(*model, probe, qm, s)) /
                             (2 * kStep);
            }
            EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-7)
                << s.what << " at trial " << trial << "\nJ =\n"
                << J << "\nfd =\n"
                << Jfd;
        }
    }
}

TEST_P(Kinematics, StationVelocityIsJacobianTimesSpeeds) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model), probe(*model);
    std::mt19937 rng(777);
    Eigen::MatrixXd J;
    for (int trial = 0; trial < kPoses; ++trial) {
        const Eigen::VectorXd q = randomPose(*model, rng), u = randomVector(model->nu(), rng, 2.0);
        setState(*model, data, q, u);
        for (const Station& s : stations(*model)) {
            calcStationJacobian(*model, data, s.body, s.p, J);
            const Eigen::Vector3d v = calcStationVelocity(*model, data, s.body, s.p);
            EXPECT_LT((v - J * u).cwiseAbs().maxCoeff(), 1e-12 * (1 + v.norm())) << s.what;
            // Directional finite difference of the position along u (q̇ = u).
            const Eigen::Vector3d vfd = (stationAt(*model, probe, q + kStep * u, s) -
                                         stationAt(*model, probe, q - kStep * u, s)) /
                                        (2 * kStep);
            EXPECT_LT((v - vfd).cwiseAbs().maxCoeff(), 1e-7) << s.what;
        }
    }
}

TEST_P(Kinematics, FrameJacobianMatchesFiniteDifferences) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model), probe(*model);
    std::mt19937 rng(4242);
    Eigen::MatrixXd J, Js;
    for (int trial = 0; trial < kPoses; ++trial) {
        const Eigen::VectorXd q = randomPose(*model, rng);
        setPosition(*model, data, q);
        for (int b = 1; b < model->numBodies(); ++b) {
            calcFrameJacobian(*model, data, b, J);
            ASSERT_EQ(J.rows(), 6);
            ASSERT_EQ(J.cols(), model->nu());
            Eigen::MatrixXd Jfd(6, model->nu());
            for (int i = 0; i < model->nq(); ++i) {
                Eigen::VectorXd qp = q, qm = q;
                qp[i] += kStep;
                qm[i] -= kStep;
                setPosition(*model, probe, qp);
                const Eigen::Isometry3d Xp = calcBodyTransform(*model, probe, b);
                setPosition(*model, probe, qm);
                const Eigen::Isometry3d Xm = calcBodyTransform(*model, probe, b);
                // Angular velocity in ground: R(q+h) R(q-h)^T = exp(2h [w]) + O(h^3).
                Jfd.col(i).head<3>() =
                    rotationVector(Xp.linear() * Xm.linear().transpose()) / (2 * kStep);
                Jfd.col(i).tail<3>() = (Xp.translation() - Xm.translation()) / (2 * kStep);
            }
            EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-7) << model->bodyNames()[b] << "\nJ =\n"
                                                             << J << "\nfd =\n"
                                                             << Jfd;
            // Linear rows are the station Jacobian of the body origin.
            calcStationJacobian(*model, data, b, Eigen::Vector3d::Zero(), Js);
            EXPECT_LT((J.bottomRows<3>() - Js).cwiseAbs().maxCoeff(), 1e-13);
        }
        // Ground does not move.
        calcFrameJacobian(*model, data, 0, J);
        EXPECT_EQ(J.cwiseAbs().maxCoeff(), 0.0);
    }
}

TEST_P(Kinematics, BodyTransformIsARigidMotionConsistentWithStations) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(99);
    const Eigen::Vector3d p(0.1, -0.2, 0.3);
    for (int trial = 0; trial < kPoses; ++trial) {
        setPosition(*model, data, randomPose(*model, rng));
        for (int b = 0; b < model->numBodies(); ++b) {
            const Eigen::Isometry3d X = calcBodyTransform(*model, data, b);
            EXPECT_LT((X.linear() * X.linear().transpose() - Eigen::Matrix3d::Identity()).norm(),
                      1e-12);
            EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
            EXPECT_LT((X * p - calcStationPosition(*model, data, b, p)).norm(), 1e-14);
        }
    }
}

TEST_P(Kinematics, StationJdotUMatchesFiniteDifferenceOfJu) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model), probe(*model);
    std::mt19937 rng(2024);
    Eigen::MatrixXd Jp, Jm;
    for (int trial = 0; trial < kPoses; ++trial) {
        const Eigen::VectorXd q = randomPose(*model, rng), u = randomVector(model->nu(), rng, 2.0);
        setState(*model, data, q, u);
        for (const Station& s : stations(*model)) {
            const Eigen::Vector3d a = calcStationJdotU(*model, data, s.body, s.p);
            setPosition(*model, probe, q + kStepJdot * u);
            calcStationJacobian(*model, probe, s.body, s.p, Jp);
            setPosition(*model, probe, q - kStepJdot * u);
            calcStationJacobian(*model, probe, s.body, s.p, Jm);
            const Eigen::Vector3d afd = (Jp * u - Jm * u) / (2 * kStepJdot);
            EXPECT_LT((a - afd).cwiseAbs().maxCoeff(),
                      std::sqrt(kStepJdot) * (1 + afd.norm()) * 1e-2)
                << s.what << ": Jdot u = " << a.transpose() << ", fd = " << afd.transpose();
        }
    }
}

TEST_P(Kinematics, StationJdotUIsZeroAtRestAndQuadraticInSpeed) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(5);
    const Eigen::VectorXd q = randomPose(*model, rng), u = randomVector(model->nu(), rng);
    const Station s{model->numBodies() - 1, Eigen::Vector3d(0.02, 0.3, -0.04), "last body"};
    setState(*model, data, q, Eigen::VectorXd::Zero(model->nu()));
    EXPECT_LT(calcStationJdotU(*model, data, s.body, s.p).norm(), 1e-15);
    setState(*model, data, q, u);
    const Eigen::Vector3d a1 = calcStationJdotU(*model, data, s.body, s.p);
    setState(*model, data, q, 3.0 * u);
    const Eigen::Vector3d a3 = calcStationJdotU(*model, data, s.body, s.p);
    EXPECT_GT(a1.norm(), 1e-3);
    EXPECT_LT((a3 - 9.0 * a1).norm(), 1e-12 * (1 + a3.norm()));
}

TEST_P(Kinematics, CenterOfMassAndJacobianMatchFiniteDifferences) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model), probe(*model);
    std::mt19937 rng(31337);
    auto comAt = [&](const Eigen::VectorXd& q) {
        setPosition(*model, probe, q);
        computeCenterOfMass(*model, probe);
        return Eigen::Vector3d(probe.com);
    };
    for (int trial = 0; trial < kPoses; ++trial) {
        const Eigen::VectorXd q = randomPose(*model, rng), u = randomVector(model->nu(), rng, 2.0);
        setState(*model, data, q, u);
        computeCenterOfMass(*model, data, true);
        // The mass-weighted mean of the body mass centers, computed here independently.
        Eigen::Vector3d com = Eigen::Vector3d::Zero();
        double mtot = 0;
        for (int b = 1; b < model->numBodies(); ++b) {
            const Eigen::Isometry3d X = calcBodyTransform(*model, data, b);
            com += model->bodyMass(b) * (X * model->bodyMassCenter(b));
            mtot += model->bodyMass(b);
        }
        com /= mtot;
        EXPECT_NEAR(mtot, model->totalMass(), 1e-12);
        EXPECT_LT((data.com - com).norm(), 1e-14);

        Eigen::MatrixXd Jfd(3, model->nu());
        for (int i = 0; i < model->nq(); ++i) {
            Eigen::VectorXd qp = q, qm = q;
            qp[i] += kStep;
            qm[i] -= kStep;
            Jfd.col(i) = (comAt(qp) - comAt(qm)) / (2 * kStep);
        }
        EXPECT_LT((data.comJacobian - Jfd).cwiseAbs().maxCoeff(), 1e-8)
            << "J =\n"
            << data.comJacobian << "\nfd =\n"
            << Jfd;
        EXPECT_LT((data.comVelocity - data.comJacobian * u).norm(), 1e-12);

        // Jdot u of the mass center: d/dh [J(q + h u) u] at h = 0.
        Eigen::MatrixXd Jp, Jm;
        setPosition(*model, probe, q + kStepJdot * u);
        computeCenterOfMass(*model, probe);
        Jp = probe.comJacobian;
        setPosition(*model, probe, q - kStepJdot * u);
        computeCenterOfMass(*model, probe);
        Jm = probe.comJacobian;
        const Eigen::Vector3d afd = (Jp * u - Jm * u) / (2 * kStepJdot);
        EXPECT_LT((data.comJdotU - afd).cwiseAbs().maxCoeff(),
                  std::sqrt(kStepJdot) * (1 + afd.norm()) * 1e-2)
            << "comJdotU = " << data.comJdotU.transpose() << ", fd = " << afd.transpose();
        EXPECT_GT(afd.norm(), 1e-3);  // the check is not vacuous
    }
}

TEST_P(Kinematics, MarkerPositionsAreStationPositions) {
    NM_REQUIRE_MODEL(model, GetParam());
    Data data(*model);
    std::mt19937 rng(8);
    setPosition(*model, data, randomPose(*model, rng));
    computeMarkerPositions(*model, data);
    ASSERT_EQ(data.markers.rows(), model->numMarkers());
    for (int k = 0; k < model->numMarkers(); ++k) {
        const Eigen::Isometry3d X = calcBodyTransform(*model, data, model->markerBody(k));
        const Eigen::Vector3d expected = X * model->markerLocation(k);
        EXPECT_LT((data.markers.row(k).transpose() - expected).norm(), 1e-14)
            << model->markerNames()[k];
    }
}

INSTANTIATE_TEST_SUITE_P(ReferenceModels, Kinematics, ::testing::Values(kGait2392, kGait10dof),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                             return std::string(info.param).find("2392") != std::string::npos
                                        ? std::string("gait2392")
                                        : std::string("gait10dof18musc");
                         });

TEST(KinematicsInput, SetPositionAndSetStateCheckSizesAndFiniteness) {
    NM_REQUIRE_MODEL(model, kGait10dof);
    Data data(*model);
    const std::string m = thrownMessage<std::invalid_argument>(
        [&] { setPosition(*model, data, Eigen::VectorXd::Zero(model->nq() + 1)); });
    EXPECT_CONTAINS(m, "q has size 11");
    EXPECT_CONTAINS(m, "expects 10");
    Eigen::VectorXd q = model->defaultQ();
    q[4] = std::nan("");
    const std::string mn =
        thrownMessage<std::invalid_argument>([&] { setPosition(*model, data, q); });
    EXPECT_CONTAINS(mn, "q[4]");
    EXPECT_CONTAINS(mn, model->coordinateNames()[4]);
    EXPECT_CONTAINS(thrownMessage<std::invalid_argument>([&] {
                        setState(*model, data, model->defaultQ(), Eigen::VectorXd::Zero(3));
                    }),
                    "u has size 3");
    Eigen::MatrixXd J;
    EXPECT_THROW(calcStationJacobian(*model, data, model->numBodies(), Eigen::Vector3d::Zero(), J),
                 std::out_of_range);
    EXPECT_THROW(calcBodyTransform(*model, data, -1), std::out_of_range);
}

}  // namespace
