// The shared fiber-equilibrium iteration on a fiber and a tendon that are springs in series, whose
// equilibrium is found independently by bisection; the lower-bound and failure outcomes.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "neuromech/muscle/fiber_equilibrium.hpp"

using namespace neuromech;

namespace {
// Fiber force k_f (l - l_f0)^3 + c (l - l_f0) in series with a tendon (no pennation) of length
// L - l and force k_t (L - l - l_t0): force error e(l) = F_fiber(l) - F_tendon(l).
struct SeriesSprings {
    double kf = 2e5, c = 1e3, lf0 = 0.08, kt = 4e4, lt0 = 0.25, L = 0.36;
    double l = 0.0, e = 0.0, dFiber = 0.0, dTendon = 0.0;
    bool throwInPartials = false;
    double error(double x) const {
        const double s = x - lf0;
        return kf * s * s * s + c * s - kt * (L - x - lt0);
    }
    EquilibriumResult solve(double guess, double minFiberLength) {
        l = guess;
        auto nothing = [] {};
        auto forceError = [&] { e = error(l); };
        auto partials = [&] {
            if (throwInPartials) throw std::runtime_error("curve out of range");
            const double s = l - lf0;
            dFiber = 3 * kf * s * s + c;
            dTendon = -kt;
        };
        return solveFiberEquilibrium({l, e, dFiber, dTendon},
                                     {nothing, nothing, nothing, forceError, partials, nothing},
                                     {"TestMuscle", "springs", 1e-8, 50, minFiberLength, 1.0});
    }
};
}  // namespace

TEST(FiberEquilibrium, SeriesSpringsConvergeToTheRoot) {
    SeriesSprings m;
    const EquilibriumResult r = m.solve(0.1, 0.01);
    ASSERT_EQ(r.status, EquilibriumStatus::Converged) << r.message;
    EXPECT_LT(std::abs(r.residual), 1e-8);
    EXPECT_GT(r.iterations, 0);
    EXPECT_LT(r.iterations, 20);
    double a = 0.08, b = 0.11;  // e(a) < 0 < e(b)
    for (int k = 0; k < 200; ++k) {
        const double mid = 0.5 * (a + b);
        (m.error(mid) > 0 ? b : a) = mid;
    }
    EXPECT_NEAR(m.l, 0.5 * (a + b), 1e-12);
}

TEST(FiberEquilibrium, FiberAtLowerBoundAndFailures) {
    SeriesSprings m;
    m.L = 0.30;  // the root lies below the minimum fiber length 0.06
    ASSERT_GT(m.error(0.06), 0.0);
    EquilibriumResult r = m.solve(0.07, 0.06);
    EXPECT_EQ(r.status, EquilibriumStatus::FiberAtLowerBound);
    EXPECT_DOUBLE_EQ(m.l, 0.06);
    // A step that throws: Failed, naming the class and the muscle, with a NaN state.
    m.throwInPartials = true;
    r = m.solve(0.1, 0.01);
    EXPECT_EQ(r.status, EquilibriumStatus::Failed);
    EXPECT_NE(r.message.find("TestMuscle 'springs'"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("curve out of range"), std::string::npos) << r.message;
    EXPECT_TRUE(std::isnan(r.state.tendonForce));
}
