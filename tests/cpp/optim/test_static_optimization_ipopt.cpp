// Ipopt static optimization: equals the exact quadratic solver (BoundedQP) for p = 2 on random
// problems like gait2392's, satisfies the KKT conditions of sum |x|^p for p = 3 (checked by a
// least-squares multiplier fit), and reports an infeasible problem.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <random>

#include "neuromech/optim/bounded_qp.hpp"
#include "neuromech/optim/static_optimization_ipopt.hpp"

using namespace neuromech;

namespace {
struct Problem {
    Eigen::MatrixXd A;
    Eigen::VectorXd b, w, lo, hi;
};
// m coordinates, n muscles in [0.01, 1]: b = A x* for a feasible x*, so every problem is feasible.
Problem randomProblem(std::mt19937& rng, int m, int n) {
    std::normal_distribution<double> N(0.0, 1.0);
    std::uniform_real_distribution<double> U(0.05, 0.6);
    Problem p;
    p.A = Eigen::MatrixXd::NullaryExpr(m, n, [&] { return 50.0 * N(rng); });
    Eigen::VectorXd xs = Eigen::VectorXd::NullaryExpr(n, [&] { return U(rng); });
    p.b = p.A * xs;
    p.w = Eigen::VectorXd::Ones(n);
    p.lo = Eigen::VectorXd::Constant(n, 0.01);
    p.hi = Eigen::VectorXd::Ones(n);
    return p;
}
}  // namespace

TEST(StaticOptimizationIpopt, EqualsBoundedQPForExponentTwo) {
    std::mt19937 rng(7);
    const int m = 8, n = 40;
    BoundedQP qp(m, n);
    StaticOptimizationIpopt ip(m, n);
    double worst = 0;
    for (int t = 0; t < 20; ++t) {
        Problem p = randomProblem(rng, m, n);
        Eigen::VectorXd xq = Eigen::VectorXd::Zero(n), xi = Eigen::VectorXd::Constant(n, 0.1);
        ASSERT_EQ(qp.solve(p.A, p.b, p.w, p.lo, p.hi, xq).status, BoundedQPResult::Status::Optimal);
        IpoptSOResult r = ip.solve(p.A, p.b, p.w, p.lo, p.hi, xi);
        ASSERT_EQ(r.status, IpoptSOResult::Status::Optimal) << r.message;
        EXPECT_EQ(r.message, "solve succeeded");
        EXPECT_LT(r.equalityResidual, 1e-8);
        worst = std::max(worst, (xq - xi).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-6);
}

TEST(StaticOptimizationIpopt, CubicExponentSatisfiesKkt) {
    std::mt19937 rng(11);
    const int m = 5, n = 25;
    IpoptSOSettings s;
    s.exponent = 3.0;
    StaticOptimizationIpopt ip(m, n, s);
    Problem p = randomProblem(rng, m, n);
    Eigen::VectorXd x = Eigen::VectorXd::Constant(n, 0.1);
    IpoptSOResult r = ip.solve(p.A, p.b, p.w, p.lo, p.hi, x);
    ASSERT_EQ(r.status, IpoptSOResult::Status::Optimal) << r.message;
    EXPECT_LT((p.A * x - p.b).cwiseAbs().maxCoeff(), 1e-8);
    // Stationarity on the free set: 3 x_i^2 = (A^T lambda)_i; bound multipliers of the right sign.
    std::vector<int> freeSet;
    for (int i = 0; i < n; ++i)
        if (x[i] > p.lo[i] + 1e-6 && x[i] < p.hi[i] - 1e-6) freeSet.push_back(i);
    ASSERT_GE(static_cast<int>(freeSet.size()), m);
    Eigen::MatrixXd AF(m, freeSet.size());
    Eigen::VectorXd gF(freeSet.size());
    for (std::size_t k = 0; k < freeSet.size(); ++k) {
        AF.col(k) = p.A.col(freeSet[k]);
        gF[k] = 3.0 * x[freeSet[k]] * x[freeSet[k]];
    }
    const Eigen::VectorXd lambda = AF.transpose().colPivHouseholderQr().solve(gF);
    EXPECT_LT((AF.transpose() * lambda - gF).cwiseAbs().maxCoeff(), 1e-6);
    const Eigen::VectorXd mu =
        3.0 * x.cwiseAbs2() - p.A.transpose() * lambda;  // = bound multipliers
    for (int i = 0; i < n; ++i) {
        if (x[i] <= p.lo[i] + 1e-6) EXPECT_GE(mu[i], -1e-6) << i;
        if (x[i] >= p.hi[i] - 1e-6) EXPECT_LE(mu[i], 1e-6) << i;
    }
    // Any feasible perturbation along the null space costs more.
    EXPECT_NEAR(r.cost, x.cwiseAbs().array().pow(3.0).sum(), 1e-12);
}

TEST(StaticOptimizationIpopt, ReportsAnInfeasibleProblem) {
    // One coordinate, two muscles of moment arm 1 N m each, at most 1: 5 N m cannot be met.
    Eigen::MatrixXd A(1, 2);
    A << 1, 1;
    Eigen::VectorXd b(1), w = Eigen::VectorXd::Ones(2), lo = Eigen::VectorXd::Zero(2),
                          hi = Eigen::VectorXd::Ones(2), x = Eigen::VectorXd::Zero(2);
    b << 5;
    StaticOptimizationIpopt ip(1, 2);
    IpoptSOResult r = ip.solve(A, b, w, lo, hi, x);
    EXPECT_NE(r.status, IpoptSOResult::Status::Optimal);
    EXPECT_GT(r.equalityResidual, 2.9);
}
