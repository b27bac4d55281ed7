// Dormand-Prince 5(4) against closed-form solutions, and its error reporting.
#include <gtest/gtest.h>

#include <cmath>

#include "neuromech/sim/integrator.hpp"

using namespace neuromech;

TEST(DormandPrince45, HarmonicOscillatorMatchesClosedForm) {
    // x'' = -w^2 x: x = cos(w t), v = -w sin(w t).
    const double w = 3.0;
    IntegratorSettings s;
    s.accuracy = 1e-10;
    s.absoluteTolerance = 1e-12;
    s.maxStep = 0.1;
    DormandPrince45 dp(2, s);
    Eigen::VectorXd y(2);
    y << 1.0, 0.0;
    std::vector<double> times;
    for (int i = 0; i <= 20; ++i) times.push_back(0.25 * i);
    double maxErr = 0.0;
    int reports = 0;
    dp.integrate(
        [&](double, const Eigen::VectorXd& x, Eigen::VectorXd& dx) {
            dx[0] = x[1];
            dx[1] = -w * w * x[0];
        },
        0.0, y, times,
        [&](double t, const Eigen::VectorXd& x) {
            ++reports;
            maxErr = std::max(maxErr, std::abs(x[0] - std::cos(w * t)));
            maxErr = std::max(maxErr, std::abs(x[1] + w * std::sin(w * t)));
        });
    EXPECT_EQ(reports, 21);
    EXPECT_LT(maxErr, 1e-8);
    EXPECT_GT(dp.stats().accepted, 10);
}

TEST(DormandPrince45, ErrorScalesWithToleranceFifthOrder) {
    // y' = -y + sin(t): the global error falls with the tolerance.
    auto run = [](double tol) {
        IntegratorSettings s;
        s.accuracy = tol;
        s.absoluteTolerance = tol;
        s.maxStep = 1.0;
        DormandPrince45 dp(1, s);
        Eigen::VectorXd y(1);
        y << 1.0;
        dp.integrate([](double t, const Eigen::VectorXd& x,
                        Eigen::VectorXd& dx) { dx[0] = -x[0] + std::sin(t); },
                     0.0, y, {5.0}, [](double, const Eigen::VectorXd&) {});
        // Exact: y = 1.5 e^-t + (sin t - cos t)/2.
        return std::abs(y[0] - (1.5 * std::exp(-5.0) + 0.5 * (std::sin(5.0) - std::cos(5.0))));
    };
    const double e1 = run(1e-5), e2 = run(1e-9);
    EXPECT_LT(e1, 1e-4);
    EXPECT_LT(e2, 1e-8);
    EXPECT_LT(e2, e1);
}

TEST(DormandPrince45, NaNDerivativeRaisesSimulationErrorNamingTheState) {
    DormandPrince45 dp(2);
    Eigen::VectorXd y = Eigen::VectorXd::Ones(2);
    std::vector<double> reported;
    try {
        dp.integrate(
            [](double t, const Eigen::VectorXd&, Eigen::VectorXd& dx) {
                dx[0] = 1.0;
                dx[1] = t > 0.5 ? std::nan("") : 0.0;
            },
            0.0, y, {0.25, 0.5, 1.0},
            [&](double t, const Eigen::VectorXd&) { reported.push_back(t); },
            {"knee_angle_r", "soleus_r.activation"});
        FAIL() << "expected SimulationError";
    } catch (const SimulationError& e) {
        EXPECT_EQ(e.index(), 1);
        EXPECT_EQ(e.quantity(), "soleus_r.activation");
        EXPECT_GT(e.time(), 0.5);
        EXPECT_NE(std::string(e.what()).find("soleus_r.activation"), std::string::npos);
    }
    // What was computed before the failure was reported.
    ASSERT_EQ(reported.size(), 2u);
    EXPECT_DOUBLE_EQ(reported[1], 0.5);
}

TEST(DormandPrince45, BlowUpIsReported) {
    IntegratorSettings s;
    s.blowupThreshold = 1e6;
    DormandPrince45 dp(1, s);
    Eigen::VectorXd y(1);
    y << 1.0;
    // y' = y^2 blows up at t = 1.
    EXPECT_THROW(dp.integrate([](double, const Eigen::VectorXd& x,
                                 Eigen::VectorXd& dx) { dx[0] = x[0] * x[0]; },
                              0.0, y, {2.0}, [](double, const Eigen::VectorXd&) {}),
                 SimulationError);
}

TEST(DormandPrince45, BadSettingsAndTimes) {
    IntegratorSettings s;
    s.accuracy = -1;
    EXPECT_THROW(DormandPrince45(1, s), std::invalid_argument);
    DormandPrince45 dp(1);
    Eigen::VectorXd y = Eigen::VectorXd::Zero(1);
    auto f = [](double, const Eigen::VectorXd&, Eigen::VectorXd& dx) { dx[0] = 0; };
    EXPECT_THROW(dp.integrate(f, 0.0, y, {0.2, 0.1}, [](double, const Eigen::VectorXd&) {}),
                 std::invalid_argument);
    Eigen::VectorXd y2 = Eigen::VectorXd::Zero(2);
    EXPECT_THROW(dp.integrate(f, 0.0, y2, {0.2}, [](double, const Eigen::VectorXd&) {}),
                 std::invalid_argument);
}
