// Pid on a known plant: the double integrator xdd = a + d, integrated exactly over each sample
// period (zero-order hold), against the continuous closed-loop solutions.
#include <gtest/gtest.h>

#include <cmath>

#include "neuromech/control/pid.hpp"

using namespace neuromech;

namespace {

// Runs the sampled loop for `T` seconds; returns the max |x - exact(t)| over the samples.
template <typename Exact>
double runDoubleIntegrator(const PidGains& g, double dt, double T, double r, double d,
                           Exact exact) {
    Pid pid(1, dt, g);
    Eigen::VectorXd R = Eigen::VectorXd::Constant(1, r), Z = Eigen::VectorXd::Zero(1), X(1), V(1);
    double x = 0, v = 0, err = 0;
    const int n = static_cast<int>(std::lround(T / dt));
    for (int k = 0; k < n; ++k) {
        err = std::fmax(err, std::abs(x - exact(k * dt)));
        X[0] = x;
        V[0] = v;
        const double a = pid.step(R, Z, X, V)[0] + d;
        x += v * dt + 0.5 * a * dt * dt;
        v += a * dt;
    }
    return err;
}

}  // namespace

TEST(Pid, CriticallyDampedPdStepMatchesContinuousLoop) {
    // kp = w^2, kd = 2 w: double pole at -w; x(t) = 1 - (1 + w t) e^{-w t}.
    const double w = 10.0;
    const PidGains g{w * w, 0.0, 2.0 * w};
    auto exact = [w](double t) { return 1.0 - (1.0 + w * t) * std::exp(-w * t); };
    const double e1 = runDoubleIntegrator(g, 1e-3, 1.5, 1.0, 0.0, exact);
    const double e2 = runDoubleIntegrator(g, 5e-4, 1.5, 1.0, 0.0, exact);
    EXPECT_LT(e1, 3e-3);
    // The sampled loop converges to the continuous one at first order in dt.
    EXPECT_NEAR(e1 / e2, 2.0, 0.1);
}

TEST(Pid, IntegralRejectsConstantDisturbanceWithTriplePole) {
    // kd = 3p, kp = 3p^2, ki = p^3: s^3 + kd s^2 + kp s + ki = (s + p)^3; a step disturbance d
    // on xdd gives X(s) = d / (s + p)^3, x(t) = d t^2 e^{-p t} / 2, back to the reference.
    const double p = 8.0, d = 2.0;
    const PidGains g{3 * p * p, p * p * p, 3 * p};
    auto exact = [p, d](double t) { return 0.5 * d * t * t * std::exp(-p * t); };
    const double e1 = runDoubleIntegrator(g, 1e-3, 3.0, 0.0, d, exact);
    const double e2 = runDoubleIntegrator(g, 5e-4, 3.0, 0.0, d, exact);
    EXPECT_LT(e1, 2e-4);  // peak 2 d / (p^2 e^2) = 8.5e-3
    EXPECT_NEAR(e1 / e2, 2.0, 0.15);
    // Without the integral the same disturbance leaves the offset d / kp.
    const PidGains pd{3 * p * p, 0.0, 3 * p};
    Pid pid(1, 1e-3, pd);
    double x = 0, v = 0;
    Eigen::VectorXd R = Eigen::VectorXd::Zero(1), Z = R, X(1), V(1);
    for (int k = 0; k < 5000; ++k) {
        X[0] = x;
        V[0] = v;
        const double a = pid.step(R, Z, X, V)[0] + d;
        x += v * 1e-3 + 0.5 * a * 1e-6;
        v += a * 1e-3;
    }
    EXPECT_NEAR(x, d / (3 * p * p), 1e-9);
}

TEST(Pid, AntiWindupClampsTheIntegral) {
    Pid pid(2, 0.01, PidGains{0.0, 1.0, 0.0, 0.05});
    const Eigen::Vector2d r(1.0, -1.0), z = Eigen::Vector2d::Zero();
    for (int k = 0; k < 100; ++k) pid.step(r, z, z, z);
    EXPECT_DOUBLE_EQ(pid.integral()[0], 0.05);
    EXPECT_DOUBLE_EQ(pid.integral()[1], -0.05);
    EXPECT_DOUBLE_EQ(pid.step(r, z, z, z)[0], 0.05);
    pid.reset();
    EXPECT_EQ(pid.integral().norm(), 0.0);
}

TEST(Pid, ReferenceRateEntersTheDerivativeTerm) {
    // Tracking a ramp r = c t exactly (x = r, xdot = rdot) needs no correction: a = 0.
    Pid pid(1, 1e-3, PidGains{50.0, 0.0, 10.0});
    const Eigen::VectorXd r = Eigen::VectorXd::Constant(1, 0.3),
                          rd = Eigen::VectorXd::Constant(1, 0.4);
    EXPECT_EQ(pid.step(r, rd, r, rd)[0], 0.0);
    EXPECT_DOUBLE_EQ(pid.step(r, rd, r, Eigen::VectorXd::Zero(1))[0], 10.0 * 0.4);
}

TEST(Pid, BadInputs) {
    EXPECT_THROW(Pid(0, 0.01, PidGains{}), std::invalid_argument);
    EXPECT_THROW(Pid(1, 0.0, PidGains{}), std::invalid_argument);
    EXPECT_THROW(Pid(1, 0.01, PidGains{-1.0}), std::invalid_argument);
    EXPECT_THROW(Pid(1, 0.01, PidGains{1.0, 0.0, 0.0, 0.0}), std::invalid_argument);
}
