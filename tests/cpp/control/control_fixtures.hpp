#pragma once
/// @file control_fixtures.hpp
/// Shared helpers of the control tests: the gait2392 models (23 DoF and the 19-DoF balance model),
/// seeded random states, dense reference matrices built independently of the controllers.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "../test_support.hpp"
#include "neuromech/multibody/dynamics.hpp"

namespace neuromech::test {

inline const std::vector<std::string> kBalanceLocked = {"hip_rotation_r", "hip_rotation_l",
                                                        "mtp_angle_r", "mtp_angle_l"};

/// The 19-DoF balance model (hip rotation and mtp locked at 0), cached; nullptr if data missing.
inline ModelPtr balanceModel() {
    static ModelPtr cached;
    if (cached) return cached;
    auto spec = referenceSpec(kGait2392);
    if (!spec) return nullptr;
    cached = Model::build(lockCoordinates(*spec, kBalanceLocked, {0, 0, 0, 0}));
    return cached;
}

#define NM_REQUIRE_BALANCE_MODEL(var)                                                        \
    auto var = ::neuromech::test::balanceModel();                                            \
    if (!var) {                                                                              \
        if (::neuromech::test::runningInCI())                                                \
            FAIL() << ::neuromech::test::missingDataMessage(::neuromech::test::kGait2392)    \
                   << " [CI is set]";                                                        \
        GTEST_SKIP() << ::neuromech::test::missingDataMessage(::neuromech::test::kGait2392); \
    }

/// Dense M^-1 by Eigen's LDLT of data.M (a reference independent of the tree factorization).
inline Eigen::MatrixXd denseMInv(const Model& model, Data& data) {
    computeMassMatrix(model, data);
    return data.M.ldlt().solve(Eigen::MatrixXd::Identity(model.nu(), model.nu()));
}

/// Three points under a foot (heel, medial and lateral forefoot) in the calcaneus frame [m].
inline std::vector<Eigen::Vector3d> footPoints() {
    return {Eigen::Vector3d(0.0, -0.01, 0.0), Eigen::Vector3d(0.17, -0.01, 0.04),
            Eigen::Vector3d(0.17, -0.01, -0.04)};
}

}  // namespace neuromech::test

namespace neuromech::test {

/// Whether T has rotation() (OrientationTask).
template <class T, class = void>
struct requires_rotation : std::false_type {};
template <class T>
struct requires_rotation<T, std::void_t<decltype(std::declval<T&>().rotation())>> : std::true_type {
};

/// Checks a task's velocity, Jacobian and Jdot u against central differences along the motion
/// q(t) = q + t u (all gait2392 speeds are coordinate rates) at a seeded random state, and that
/// xdot = J u. `position` maps the task's x (or, for orientations, is unused: pass rotation=true
/// and the task's rotation() is differenced instead).
template <class T>
void expectTaskMatchesFiniteDifferences(const Model& model, T& task, std::mt19937& rng,
                                        bool rotation = false) {
    Data data(model);
    const Eigen::VectorXd q = randomPose(model, rng), u = randomVector(model.nu(), rng);
    const double h = 1e-6;
    auto at = [&](double t) {
        setState(model, data, q + t * u, u);
        task.update(model, data);
    };
    at(h);
    const Eigen::VectorXd xp = task.position();
    const Eigen::MatrixXd Jp = task.jacobian();
    Eigen::Matrix3d Rp = Eigen::Matrix3d::Identity();
    if constexpr (requires_rotation<T>::value) Rp = task.rotation();
    at(-h);
    const Eigen::VectorXd xm = task.position();
    const Eigen::MatrixXd Jm = task.jacobian();
    Eigen::Matrix3d Rm = Eigen::Matrix3d::Identity();
    if constexpr (requires_rotation<T>::value) Rm = task.rotation();
    at(0);
    Eigen::VectorXd vFd;
    if (rotation) {
        const Eigen::AngleAxisd aa(Rp * Rm.transpose());
        vFd = aa.axis() * aa.angle() / (2 * h);
    } else {
        vFd = (xp - xm) / (2 * h);
    }
    const Eigen::VectorXd aFd = (Jp - Jm) * u / (2 * h);
    const double vs = std::max(1.0, vFd.cwiseAbs().maxCoeff());
    const double as = std::max(1.0, aFd.cwiseAbs().maxCoeff());
    EXPECT_LT((task.velocity() - vFd).cwiseAbs().maxCoeff() / vs, 1e-7) << task.name();
    EXPECT_LT((task.jacobian() * u - task.velocity()).cwiseAbs().maxCoeff() / vs, 1e-12)
        << task.name();
    EXPECT_LT((task.jdotU() - aFd).cwiseAbs().maxCoeff() / as, 1e-6) << task.name();
    if (!rotation) {
        // Jacobian columns against differences of x along each coordinate.
        Eigen::MatrixXd Jfd(task.dim(), model.nu());
        for (int i = 0; i < model.nu(); ++i) {
            Eigen::VectorXd qp = q, qm = q;
            qp[i] += h;
            qm[i] -= h;
            setState(model, data, qp, u);
            task.update(model, data);
            const Eigen::VectorXd a = task.position();
            setState(model, data, qm, u);
            task.update(model, data);
            Jfd.col(i) = (a - task.position()) / (2 * h);
        }
        at(0);
        EXPECT_LT((task.jacobian() - Jfd).cwiseAbs().maxCoeff(), 1e-7) << task.name();
    }
}

}  // namespace neuromech::test
