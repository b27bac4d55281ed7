// SupportSurface: the trapezoidal profile against its defining identities (finite differences
// of position give velocity, of velocity give acceleration; distance, peak speed, timing).
#include <gtest/gtest.h>

#include <cmath>

#include "neuromech/contact/support_surface.hpp"

using namespace neuromech;

TEST(SupportSurface, TrapezoidProfileIsExact) {
    // CAREN-style: 6 cm at 40 cm/s, 4 m/s^2, along -z... here along a skew direction.
    TrapezoidalTranslation m;
    m.distance = 0.06;
    m.peakSpeed = 0.4;
    m.acceleration = 4.0;
    m.direction = Eigen::Vector3d(2, 0, 0);
    m.onsetTime = 0.5;
    const SupportSurface s(m);
    // ta = 0.1 s (4 cm... 2 cm each ramp), cruise 0.02 m at 0.4 m/s = 0.05 s.
    EXPECT_NEAR(s.endTime(), 0.5 + 0.1 + 0.05 + 0.1, 1e-15);
    EXPECT_DOUBLE_EQ(s.reachedSpeed(), 0.4);
    EXPECT_EQ(s.calcKinematics(0.0).position.norm(), 0.0);
    EXPECT_EQ(s.calcKinematics(0.5).velocity.norm(), 0.0);
    EXPECT_NEAR(s.calcKinematics(0.6).position.x(), 0.02, 1e-15);
    EXPECT_NEAR(s.calcKinematics(0.6).velocity.x(), 0.4, 1e-14);
    EXPECT_NEAR(s.calcKinematics(0.625).velocity.x(), 0.4, 1e-15);
    EXPECT_NEAR(s.calcKinematics(0.625).position.x(), 0.03, 1e-15);  // midpoint by symmetry
    EXPECT_NEAR(s.calcKinematics(2.0).position.x(), 0.06, 1e-15);
    EXPECT_EQ(s.calcKinematics(2.0).velocity.norm(), 0.0);
    EXPECT_DOUBLE_EQ(s.calcKinematics(0.55).acceleration.x(), 4.0);
    EXPECT_DOUBLE_EQ(s.calcKinematics(0.7).acceleration.x(), -4.0);
    EXPECT_EQ(s.calcKinematics(0.62).acceleration.norm(), 0.0);
    EXPECT_EQ(s.calcKinematics(0.62).position.y(), 0.0);
    // Finite differences at many times (away from the switching instants).
    const double h = 1e-6;
    for (double t = 0.4013; t < 0.9; t += 0.0117) {
        const auto k = s.calcKinematics(t), kp = s.calcKinematics(t + h),
                   km = s.calcKinematics(t - h);
        EXPECT_NEAR((kp.position.x() - km.position.x()) / (2 * h), k.velocity.x(), 1e-8) << t;
        EXPECT_NEAR((kp.velocity.x() - km.velocity.x()) / (2 * h), k.acceleration.x(), 1e-6) << t;
    }
    // Continuity of position and velocity at the switches.
    for (double t : {0.5, 0.6, 0.65, 0.75}) {
        const auto a = s.calcKinematics(t - 1e-12), b = s.calcKinematics(t + 1e-12);
        EXPECT_NEAR(a.position.x(), b.position.x(), 1e-11);
        EXPECT_NEAR(a.velocity.x(), b.velocity.x(), 1e-10);
    }
}

TEST(SupportSurface, TriangleWhenPeakIsNotReached) {
    TrapezoidalTranslation m;
    m.distance = 0.01;
    m.peakSpeed = 1.0;
    m.acceleration = 4.0;
    m.direction = Eigen::Vector3d(0, 0, -1);
    const SupportSurface s(m);
    EXPECT_NEAR(s.reachedSpeed(), std::sqrt(0.04), 1e-15);
    EXPECT_NEAR(s.endTime(), 2 * 0.05, 1e-15);
    EXPECT_NEAR(s.calcKinematics(0.05).velocity.z(), -0.2, 1e-15);
    EXPECT_NEAR(s.calcKinematics(1.0).position.z(), -0.01, 1e-15);
}

TEST(SupportSurface, BadInputsAreClearErrors) {
    TrapezoidalTranslation m;
    m.distance = -0.1;
    EXPECT_THROW(SupportSurface{m}, std::invalid_argument);
    m.distance = 0.06;
    m.peakSpeed = 0;
    EXPECT_THROW(SupportSurface{m}, std::invalid_argument);
    m.peakSpeed = 0.4;
    m.direction.setZero();
    try {
        SupportSurface s(m);
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("direction"), std::string::npos) << e.what();
    }
}
