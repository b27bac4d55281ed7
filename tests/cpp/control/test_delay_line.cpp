// DelayLine: output at period k is the input at period k - N, exactly, at any rate.
#include <gtest/gtest.h>

#include "neuromech/control/delay_line.hpp"

using namespace neuromech;

TEST(DelayLine, DelaysByExactlyNPeriods) {
    for (double rate : {100.0, 200.0, 500.0, 1000.0}) {
        DelayLine d = DelayLine::fromDuration(2, 0.060, rate, Eigen::Vector2d(-1, -2));
        const int n = static_cast<int>(std::lround(0.06 * rate));
        ASSERT_EQ(d.delaySamples(), n) << rate;
        for (int k = 0; k < 3 * n + 5; ++k) {
            const Eigen::Vector2d x(k, 10.0 * k);
            const Eigen::VectorXd y = d.push(x);
            if (k < n) {
                EXPECT_EQ(y[0], -1.0);
                EXPECT_EQ(y[1], -2.0);
            } else {
                EXPECT_EQ(y[0], k - n) << "rate " << rate << " k " << k;
                EXPECT_EQ(y[1], 10.0 * (k - n));
            }
        }
    }
    DelayLine zero(1, 0);
    EXPECT_EQ(zero.push(Eigen::VectorXd::Constant(1, 3.5))[0], 3.5);
}

TEST(DelayLine, BadInputs) {
    EXPECT_THROW(DelayLine::fromDuration(1, 0.0601, 1000.0), std::invalid_argument);
    EXPECT_THROW(DelayLine::fromDuration(1, 0.06, 0.0), std::invalid_argument);
    EXPECT_THROW(DelayLine(0, 3), std::invalid_argument);
    DelayLine d(3, 2);
    EXPECT_THROW(d.push(Eigen::VectorXd::Zero(2)), std::invalid_argument);
}
