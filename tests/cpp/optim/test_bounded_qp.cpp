// The static-optimization QP: optimality certified by the KKT conditions on random problems, a
// hand-solved case, warm starts, and infeasibility reporting.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
    Eigen::VectorXd b(1), w = Eigen::VectorXd::Ones(2), lo = Eigen::VectorXd::Zero(2), hi(2),
                          x = Eigen::VectorXd::Zero(2);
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
    EXPECT_NEAR(qp.lambda()[0], 0.8, 1e-12);            // d cost / d b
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
    EXPECT_EQ(r.status, BoundedQPResult::Status::Infeasible);
    ASSERT_EQ(r.unmetRows.size(), 1u);  // row 0 (x0 = 0.5) is met
    EXPECT_EQ(r.unmetRows[0], 1);
    EXPECT_NEAR(r.equalityResidual, 3.0, 1e-8);
}

TEST(BoundedQP, BadInput) {
    BoundedQP qp(1, 2);
    Eigen::MatrixXd A = Eigen::MatrixXd::Ones(1, 2);
    Eigen::VectorXd b = Eigen::VectorXd::Ones(1), w = Eigen::VectorXd::Ones(2),
                    lo = Eigen::VectorXd::Zero(2), hi = Eigen::VectorXd::Ones(2),
                    x = Eigen::VectorXd::Zero(2);
    w[0] = 0;
    EXPECT_THROW(qp.solve(A, b, w, lo, hi, x), std::invalid_argument);
    w[0] = 1;
    Eigen::MatrixXd A3 = Eigen::MatrixXd::Ones(1, 3);
    EXPECT_THROW(qp.solve(A3, b, w, lo, hi, x), std::invalid_argument);
}

TEST(BoundedQP, InfeasibleProblemIsCertifiedInFewIterations) {
    // Row 0 asks 3 from two variables in [0, 1] (at most 2); row 1 can be met. Bounded least
    // squares by hand: x0 = x1 = 1 (shortfall 1), and the cheapest x2 - x3 = 0.5 in the box is
    // x2 = 0.5, x3 = 0.
    Eigen::MatrixXd A(2, 4);
    A << 1, 1, 0, 0, 0, 0, 1, -1;
    Eigen::VectorXd b(2), w = Eigen::VectorXd::Ones(4), lo = Eigen::VectorXd::Zero(4),
                          hi = Eigen::VectorXd::Ones(4), x = Eigen::VectorXd::Zero(4);
    b << 3.0, 0.5;
    BoundedQP qp(2, 4);
    const auto r = qp.solve(A, b, w, lo, hi, x);
    EXPECT_EQ(r.status, BoundedQPResult::Status::Infeasible);
    EXPECT_LE(r.iterations, 1);  // was 500 (iteration_limit) without the certificate
    EXPECT_LE(r.phase1Iterations, 40);
    ASSERT_EQ(r.unmetRows.size(), 1u);
    EXPECT_EQ(r.unmetRows[0], 0);
    EXPECT_NEAR(r.equalityResidual, 1.0, 1e-8);
    EXPECT_NEAR(x[0], 1.0, 1e-8);
    EXPECT_NEAR(x[1], 1.0, 1e-8);
    EXPECT_NEAR(x[2], 0.5, 1e-6);
    EXPECT_NEAR(x[3], 0.0, 1e-8);
}

TEST(BoundedQP, RandomInfeasibleProblemsGiveBoundedLeastSquares) {
    // Static optimization without strength: coordinate 0's generalized force exceeds what the
    // muscles (all pulling one way about it) can give. Checked: status, few iterations, x solves
    // min |A x - b| over the box (projected gradient of 1/2 |A x - b|^2 is zero), and the residual
    // y = b - A x is a Farkas certificate (b.y > max over the box of y.A x).
    std::mt19937 rng(7);
    std::normal_distribution<double> N(0.0, 1.0);
    const int m = 5, n = 30;
    BoundedQP qp(m, n);
    for (int trial = 0; trial < 20; ++trial) {
        Eigen::MatrixXd A(m, n);
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < n; ++j) A(i, j) = i == 0 ? 0.1 + std::abs(N(rng)) : N(rng);
        Eigen::VectorXd w = Eigen::VectorXd::Ones(n), lo = Eigen::VectorXd::Constant(n, 0.01),
                        hi = Eigen::VectorXd::Ones(n), x = Eigen::VectorXd::Zero(n);
        Eigen::VectorXd b = A * Eigen::VectorXd::Constant(n, 0.5);
        b[0] = 1.2 * A.row(0).sum();  // more than every muscle at full activation
        const auto r = qp.solve(A, b, w, lo, hi, x);
        ASSERT_EQ(r.status, BoundedQPResult::Status::Infeasible) << "trial " << trial;
        EXPECT_LE(r.iterations, 2) << "trial " << trial;
        EXPECT_LE(r.phase1Iterations, 150) << "trial " << trial;
        ASSERT_FALSE(r.unmetRows.empty());
        EXPECT_EQ(r.unmetRows[0], 0);
        const Eigen::VectorXd y = b - A * x, g = A.transpose() * y;
        double support = 0.0;
        for (int j = 0; j < n; ++j) {
            support += std::max(g[j] * lo[j], g[j] * hi[j]);
            // Projected gradient of 1/2 |A x - b|^2 (= -g): zero when free, pointing out at a
            // bound.
            const double pg = x[j] <= lo[j] + 1e-9   ? std::max(g[j], 0.0)
                              : x[j] >= hi[j] - 1e-9 ? std::min(g[j], 0.0)
                                                     : g[j];
            EXPECT_LT(std::abs(pg), 1e-6 * (1.0 + g.cwiseAbs().maxCoeff()))
                << "trial " << trial << " x" << j;
        }
        EXPECT_GT(b.dot(y) - support, 1e-3 * y.squaredNorm()) << "trial " << trial;
        // The solver restarts cold after a failure and still solves a feasible frame.
        b[0] = 0.5 * A.row(0).sum();
        const auto r2 = qp.solve(A, b, w, lo, hi, x);
        EXPECT_EQ(r2.status, BoundedQPResult::Status::Optimal) << "trial " << trial;
    }
}

TEST(BoundedQP, FeasibleOnlyAtActiveBoundsStaysOptimal) {
    // b on the boundary of what the box can give: the only feasible x has every variable at its
    // upper bound (the certificate must not fire); a shade more is infeasible.
    Eigen::MatrixXd A(2, 3);
    A << 1, 1, 0, 0, 1, 1;
    Eigen::VectorXd b(2), w = Eigen::VectorXd::Ones(3), lo = Eigen::VectorXd::Zero(3),
                          hi = Eigen::VectorXd::Ones(3), x = Eigen::VectorXd::Zero(3);
    b << 2.0, 2.0;
    BoundedQP qp(2, 3);
    auto r = qp.solve(A, b, w, lo, hi, x);
    EXPECT_EQ(r.status, BoundedQPResult::Status::Optimal);
    EXPECT_LT(r.equalityResidual, 1e-10);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(x[j], 1.0, 1e-10);
    EXPECT_TRUE(r.unmetRows.empty());
    b[1] = 2.0 + 1e-6;
    r = qp.solve(A, b, w, lo, hi, x);
    EXPECT_EQ(r.status, BoundedQPResult::Status::Infeasible);
    ASSERT_EQ(r.unmetRows.size(), 1u);
    EXPECT_EQ(r.unmetRows[0], 1);
    EXPECT_NEAR(r.equalityResidual, 1e-6, 1e-9);
}
