// The shared fiber-equilibrium iteration on a fiber and a tendon that are springs in series, whose
// equilibrium is known in closed form; the lower-bound and failure outcomes.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "neuromech/muscle/fiber_equilibrium.hpp"

using namespace neuromech;

namespace {
// Fiber force k_f (l - l_f0)^3 + c (l - l_f0) along a straight tendon (no pennation) of length
// L - l with force k_t (L - l - l_t0): the force error e(l) = F_fiber(l) - F_tendon(l).
struct SeriesSprings {
    double kf = 2e5, c = 1e3, lf0 = 0.08, kt = 4e4, lt0 = 0.25, L = 0.36;
    double l = 0.0, e = 0.0;
    double error(double x) const {
        const double s = x - lf0;
        return kf * s * s * s + c * s - kt * (L - x - lt0);
    }
    double slope() const {
        const double s = l - lf0;
        return 3 * kf * s * s + c + kt;
    }
};

FiberEquilibriumSettings settings(double minFiberLength) {
    FiberEquilibriumSettings set;
    set.muscleClass = "TestMuscle";
    set.name = "springs";
    set.tolerance = 1e-8;
    set.maxIterations = 50;
    set.minFiberLength = minFiberLength;
    set.activation = 1.0;
    return set;
}
}  // namespace

TEST(FiberEquilibrium, SeriesSpringsConvergeToTheRoot) {
    SeriesSprings m;
    auto start = [&] { return m.e = m.error(m.l); };
    auto errorAt = [&](double x) {
        m.l = x;
        return m.e = m.error(x);
    };
    auto slope = [&] { return m.slope(); };
    auto accept = [] {};
    m.l = 0.1;  // initial guess
    double lce = m.l;
    const EquilibriumResult r =
        solveFiberEquilibrium(lce, {start, errorAt, slope, accept}, settings(0.01));
    ASSERT_EQ(r.status, EquilibriumStatus::Converged) << r.message;
    EXPECT_LT(std::abs(r.residual), 1e-8);
    EXPECT_GT(r.iterations, 0);
    EXPECT_LT(r.iterations, 20);
    // The root by bisection (independent of the Newton iteration).
    double a = 0.08, b = 0.11;
    for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (a + b);
        (m.error(mid) > 0 ? b : a) = mid;
    }
    EXPECT_NEAR(lce, 0.5 * (a + b), 1e-12);
    EXPECT_NEAR(m.error(lce), 0.0, 1e-8);
}

TEST(FiberEquilibrium, FiberAtLowerBoundAndFailures) {
    SeriesSprings m;
    m.L = 0.30;  // root below the minimum fiber length 0.06
    m.lf0 = 0.08;
    auto start = [&] { return m.e = m.error(m.l); };
    auto errorAt = [&](double x) {
        m.l = x;
        return m.e = m.error(x);
    };
    auto slope = [&] { return m.slope(); };
    auto accept = [] {};
    m.l = 0.07;
    double lce = m.l;
    EquilibriumResult r =
        solveFiberEquilibrium(lce, {start, errorAt, slope, accept}, settings(0.06));
    ASSERT_GT(m.error(0.06), 0.0);  // even the shortest fiber pulls harder than the tendon
    EXPECT_EQ(r.status, EquilibriumStatus::FiberAtLowerBound);
    EXPECT_DOUBLE_EQ(lce, 0.06);
    // A step that throws: Failed, with the class and the muscle named.
    auto throwing = [](double) -> double { throw std::runtime_error("curve out of range"); };
    m.l = 0.1;
    lce = m.l;
    r = solveFiberEquilibrium(lce, {start, throwing, slope, accept}, settings(0.01));
    EXPECT_EQ(r.status, EquilibriumStatus::Failed);
    EXPECT_NE(r.message.find("TestMuscle 'springs'"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("curve out of range"), std::string::npos) << r.message;
    EXPECT_TRUE(std::isnan(r.state.tendonForce));
}
