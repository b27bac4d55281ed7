// The static-optimization QP: optimality certified by the KKT conditions on random problems, a
// hand-solved case, warm starts, and infeasibility reporting.
#include <gtest/gtest.h>

#include <random>

#include "neuromech/optim/bounded_qp.hpp"

using namespace neuromech;

namespace {
// Checks stationarity, feasibility, sign and complementarity of the multipliers.
void expectKkt(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& w,
               const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const Eigen::VectorXd& x,
               const BoundedQP& qp) {
    EXPECT_LT((A * x - b).cwiseAbs().maxCoeff(), 1e-9);
    const Eigen::VectorXd grad = w.cwiseProduct(x) - A.transpose() * qp.lambda();
    for (int i = 0; i < x.size(); ++i) {
        EXPECT_GE(x[i], lo[i] - 1e-12);
        EXPECT_LE(x[i], hi[i] + 1e-12);
        const bool atLo = x[i] <= lo[i] + 1e-12, atHi = x[i] >= hi[i] - 1e-12;
        if (!atLo && !atHi) {
            EXPECT_NEAR(grad[i], 0.0, 1e-8) << "free variable " << i;
        } else if (atLo) {
            EXPECT_GE(grad[i], -1e-8) << "lower bound of " << i << " should not bind";
        } else {
            EXPECT_LE(grad[i], 1e-8) << "upper bound of " << i << " should not bind";
        }
    }
}
}  // namespace

TEST(BoundedQP, HandSolvedTwoVariables) {
    // min 1/2 (x0^2 + x1^2) s.t. x0 + x1 = 1: x = (0.5, 0.5); with x1 <= 0.2: x = (0.8, 0.2).
    Eigen::MatrixXd A(1, 2);
    A << 1, 1;
    Eigen::VectorXd b(1), w = Eigen::VectorXd::Ones(2), lo = Eigen::VectorXd::Zero(2), hi(2), x = Eigen::VectorXd::Zero(2);
    b << 1;
    hi << 1, 1;
    BoundedQP qp(1, 2);
    auto r = qp.solve(A, b, w, lo, hi, x);
    EXPECT_EQ(r.status, BoundedQPResult::Status::Optimal);
    EXPECT_NEAR(x[0], 0.5, 1e-12);
    EXPECT_NEAR(x[1], 0.5, 1e-12);
    hi[1] = 0.2;
    r = qp.solve(A, b, w, lo, hi, x);
    EXPECT_NEAR(x[0], 0.8, 1e-12);
    EXPECT_NEAR(x[1], 0.2, 1e-12);
    EXPECT_NEAR(qp.lambda()[0], 0.8, 1e-12);       // d cost / d b
    EXPECT_NEAR(qp.boundMultipliers()[1], 0.6, 1e-10);  // upper bound of x1 active
}

TEST(BoundedQP, RandomProblemsSatisfyKkt) {
    std::mt19937 rng(42);
    std::normal_distribution<double> N(0.0, 1.0);
    std::uniform_real_distribution<double> U(0.2, 3.0);
    const int m = 6, n = 40;  // like 6 coordinates, 40 muscles
    BoundedQP qp(m, n);
    for (int trial = 0; trial < 200; ++trial) {
        Eigen::MatrixXd A(m, n);
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < n; ++j) A(i, j) = N(rng);
        Eigen::VectorXd w(n), lo = Eigen::VectorXd::Zero(n), hi = Eigen::VectorXd::Ones(n);
        for (int j = 0; j < n; ++j) w[j] = U(rng);
        // A feasible right-hand side from a random point in the box.
        Eigen::VectorXd x0(n);
        for (int j = 0; j < n; ++j) x0[j] = std::uniform_real_distribution<double>(0, 1)(rng);
        const Eigen::VectorXd b = A * x0;
        Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
        auto r = qp.solve(A, b, w, lo, hi, x);
        ASSERT_EQ(r.status, BoundedQPResult::Status::Optimal) << "trial " << trial;
        expectKkt(A, b, w, lo, hi, x, qp);
        // Warm start from the solution: converges at once to the same point.
        Eigen::VectorXd x2 = x;
        auto r2 = qp.solve(A, b, w, lo, hi, x2);
        EXPECT_LE(r2.iterations, 1);
        EXPECT_LT((x2 - x).cwiseAbs().maxCoeff(), 1e-10);
    }
}

TEST(BoundedQP, InfeasibleRowsAreReported) {
    // Row 1 asks 5 from variables that can give at most 2.
    Eigen::MatrixXd A(2, 3);
    A << 1, 0, 0, 0, 1, 1;
    Eigen::VectorXd b(2), w = Eigen::VectorXd::Ones(3), lo = Eigen::VectorXd::Zero(3),
        hi = Eigen::VectorXd::Ones(3), x = Eigen::VectorXd::Zero(3);
    b << 0.5, 5.0;
    BoundedQP qp(2, 3);
    auto r = qp.solve(A, b, w, lo, hi, x);
    EXPECT_NE(r.status, BoundedQPResult::Status::Optimal);
    ASSERT_FALSE(r.unmetRows.empty());
    EXPECT_EQ(r.unmetRows[0], 1);
    EXPECT_GT(r.equalityResidual, 1.0);
}

TEST(BoundedQP, BadInput) {
    BoundedQP qp(1, 2);
    Eigen::MatrixXd A = Eigen::MatrixXd::Ones(1, 2);
    Eigen::VectorXd b = Eigen::VectorXd::Ones(1), w = Eigen::VectorXd::Ones(2), lo = Eigen::VectorXd::Zero(2),
                    hi = Eigen::VectorXd::Ones(2), x = Eigen::VectorXd::Zero(2);
    w[0] = 0;
    EXPECT_THROW(qp.solve(A, b, w, lo, hi, x), std::invalid_argument);
    w[0] = 1;
    Eigen::MatrixXd A3 = Eigen::MatrixXd::Ones(1, 3);
    EXPECT_THROW(qp.solve(A3, b, w, lo, hi, x), std::invalid_argument);
}

