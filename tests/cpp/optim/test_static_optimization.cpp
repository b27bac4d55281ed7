// One static-optimization frame against its closed form, and strength limits reported.
#include <gtest/gtest.h>

#include "neuromech/optim/static_optimization.hpp"

using namespace neuromech;

TEST(StaticOptimizationSolver, TwoMusclesOneJointClosedForm) {
    // tau = r1 f1 a1 + r2 f2 a2, min a1^2 + a2^2: a_i = tau r_i f_i / sum (r_j f_j)^2.
    StaticOptimizationSolver so(1, 2, 0);
    Eigen::MatrixXd R(2, 1), G(1, 0);
    R << 0.05, 0.02;
    Eigen::VectorXd f(2), tau(1), lo = Eigen::VectorXd::Zero(2), hi = Eigen::VectorXd::Ones(2),
                                  a(2);
    f << 1000, 3000;
    tau << 30.0;
    auto r = so.solve(R, f, G, tau, lo, hi, a);
    const double k1 = 50, k2 = 60, den = k1 * k1 + k2 * k2;
    EXPECT_EQ(r.qp.status, BoundedQPResult::Status::Optimal);
    EXPECT_NEAR(a[0], 30 * k1 / den, 1e-12);
    EXPECT_NEAR(a[1], 30 * k2 / den, 1e-12);
    EXPECT_LT(r.torqueResidual, 1e-10);
    // Beyond their strength (110 N m): infeasible, the joint reported.
    tau << 200.0;
    r = so.solve(R, f, G, tau, lo, hi, a);
    EXPECT_NE(r.qp.status, BoundedQPResult::Status::Optimal);
    ASSERT_EQ(r.qp.unmetRows.size(), 1u);
    EXPECT_EQ(r.qp.unmetRows[0], 0);
    EXPECT_NEAR(a[0], 1.0, 1e-9);
    EXPECT_NEAR(a[1], 1.0, 1e-9);
}
