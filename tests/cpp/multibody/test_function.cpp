// Tests of FunctionSpec / Function1D (function.hpp): splines against their defining properties
// and finite differences, the other function types against closed forms, and validate() errors.
#include <SimTKcommon.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "../test_support.hpp"
#include "neuromech/multibody/function.hpp"

using namespace neuromech;

namespace {

// Knots of a gait2392-like knee translation spline (uneven spacing), in radians and meters.
const std::vector<double> kKneeX = {-2.0944,   -1.74533, -1.39626, -1.0472,  -0.698132, -0.349066,
                                    -0.174533, 0.197344, 0.337395, 0.490178, 1.52146,   2.0944};
const std::vector<double> kKneeY = {-0.0032, 0.00179,   0.00411,   0.0041,    0.00212,   -0.001,
                                    -0.0031, -0.005227, -0.005435, -0.005574, -0.005435, -0.00525};

double cubic(double x) { return 0.3 * x * x * x - 1.2 * x * x + 0.7 * x - 0.25; }
double cubic1(double x) { return 0.9 * x * x - 2.4 * x + 0.7; }
double cubic2(double x) { return 1.8 * x - 2.4; }

// Central differences of f at x with step h.
template <class F>
double centralD1(F f, double x, double h) {
    return (f(x + h) - f(x - h)) / (2 * h);
}
template <class F>
double centralD2(F f, double x, double h) {
    return (f(x + h) - 2 * f(x) + f(x - h)) / (h * h);
}

std::string validateMessage(const FunctionSpec& f) {
    try {
        f.validate("ctx");
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(SimmSpline, InterpolatesKnotsExactly) {
    Function1D f(FunctionSpec::simmSpline(kKneeX, kKneeY));
    for (size_t i = 0; i < kKneeX.size(); ++i)
        EXPECT_NEAR(f.value(kKneeX[i]), kKneeY[i], 1e-15) << "knot " << i;
}

TEST(SimmSpline, DerivativesMatchCentralDifferences) {
    Function1D f(FunctionSpec::simmSpline(kKneeX, kKneeY));
    auto v = [&](double x) { return f.value(x); };
    auto d1 = [&](double x) { return f.derivative(x, 1); };
    const double h = 1e-6;
    // Points inside intervals (away from knots, where the second derivative is only C0).
    for (size_t i = 0; i + 1 < kKneeX.size(); ++i) {
        for (double t : {0.21, 0.5, 0.83}) {
            const double x = kKneeX[i] + t * (kKneeX[i + 1] - kKneeX[i]);
            EXPECT_NEAR(f.derivative(x, 1), centralD1(v, x, h), std::sqrt(h) * 1e-2) << "x=" << x;
            EXPECT_NEAR(f.derivative(x, 2), centralD1(d1, x, h), std::sqrt(h) * 1e-1) << "x=" << x;
            EXPECT_NEAR(f.derivative(x, 2), centralD2(v, x, 1e-4), 1e-4) << "x=" << x;
        }
    }
}

TEST(SimmSpline, IsC2AtInteriorKnots) {
    // A cubic spline's value, slope and curvature are continuous at every interior knot.
    Function1D f(FunctionSpec::simmSpline(kKneeX, kKneeY));
    const double e = 1e-9;
    for (size_t i = 1; i + 1 < kKneeX.size(); ++i) {
        const double x = kKneeX[i];
        EXPECT_NEAR(f.value(x - e), f.value(x + e), 1e-10);
        EXPECT_NEAR(f.derivative(x - e, 1), f.derivative(x + e, 1), 1e-7);
        EXPECT_NEAR(f.derivative(x - e, 2), f.derivative(x + e, 2), 1e-5);
    }
}

TEST(SimmSpline, ReproducesACubicExactly) {
    // The FMM end conditions match third divided differences, so data sampled from any cubic
    // yields that cubic: values, first and second derivatives everywhere inside the knots.
    const std::vector<double> x = {-1.0, -0.6, -0.1, 0.3, 0.45, 1.1, 1.6, 2.5};
    std::vector<double> y;
    for (double xi : x) y.push_back(cubic(xi));
    Function1D f(FunctionSpec::simmSpline(x, y));
    for (double s = -1.0; s <= 2.5; s += 0.0625) {
        EXPECT_NEAR(f.value(s), cubic(s), 1e-12) << "x=" << s;
        EXPECT_NEAR(f.derivative(s, 1), cubic1(s), 1e-11) << "x=" << s;
        EXPECT_NEAR(f.derivative(s, 2), cubic2(s), 1e-10) << "x=" << s;
        EXPECT_NEAR(f.derivative(s, 3), 1.8, 1e-9) << "x=" << s;
    }
}

TEST(SimmSpline, ReproducesACubicWithFourPoints) {
    const std::vector<double> x = {0.0, 0.5, 1.7, 2.0};
    std::vector<double> y;
    for (double xi : x) y.push_back(cubic(xi));
    Function1D f(FunctionSpec::simmSpline(x, y));
    for (double s : {0.0, 0.1, 0.77, 1.3, 1.99, 2.0}) {
        EXPECT_NEAR(f.value(s), cubic(s), 1e-12) << "x=" << s;
        EXPECT_NEAR(f.derivative(s, 1), cubic1(s), 1e-11) << "x=" << s;
        EXPECT_NEAR(f.derivative(s, 2), cubic2(s), 1e-10) << "x=" << s;
    }
}

TEST(SimmSpline, ThreePointsReproduceAParabola) {
    // With 3 points FMM uses zero third derivatives at the ends: the interpolating parabola.
    auto p = [](double x) { return 2.0 * x * x - x + 0.5; };
    Function1D f(FunctionSpec::simmSpline({-1.0, 0.5, 2.0}, {p(-1.0), p(0.5), p(2.0)}));
    for (double s : {-1.0, -0.3, 0.5, 1.2, 2.0}) {
        EXPECT_NEAR(f.value(s), p(s), 1e-12) << "x=" << s;
        EXPECT_NEAR(f.derivative(s, 1), 4.0 * s - 1.0, 1e-11) << "x=" << s;
        EXPECT_NEAR(f.derivative(s, 2), 4.0, 1e-10) << "x=" << s;
    }
}

TEST(SimmSpline, TwoPointsIsTheLine) {
    Function1D f(FunctionSpec::simmSpline({1.0, 3.0}, {2.0, -2.0}));
    for (double s : {0.0, 1.0, 1.5, 3.0, 4.0}) {
        EXPECT_NEAR(f.value(s), 2.0 - 2.0 * (s - 1.0), 1e-14) << "x=" << s;
        EXPECT_NEAR(f.derivative(s, 1), -2.0, 1e-14) << "x=" << s;
        EXPECT_NEAR(f.derivative(s, 2), 0.0, 1e-14) << "x=" << s;
    }
}

TEST(SimmSpline, ExtrapolatesLinearlyWithEndSlopes) {
    Function1D f(FunctionSpec::simmSpline(kKneeX, kKneeY));
    const double x0 = kKneeX.front(), xn = kKneeX.back();
    const double s0 = f.derivative(x0, 1), sn = f.derivative(xn, 1);
    // The end slopes are the spline's own one-sided slopes at the end knots.
    EXPECT_NEAR(s0, (f.value(x0 + 1e-7) - f.value(x0)) / 1e-7, 1e-5);
    EXPECT_NEAR(sn, (f.value(xn) - f.value(xn - 1e-7)) / 1e-7, 1e-5);
    for (double d : {1e-3, 0.1, 1.0, 10.0}) {
        EXPECT_NEAR(f.value(x0 - d), kKneeY.front() - d * s0, 1e-14 + 1e-14 * d);
        EXPECT_NEAR(f.value(xn + d), kKneeY.back() + d * sn, 1e-14 + 1e-14 * d);
        EXPECT_DOUBLE_EQ(f.derivative(x0 - d, 1), s0);
        EXPECT_DOUBLE_EQ(f.derivative(xn + d, 1), sn);
        EXPECT_EQ(f.derivative(x0 - d, 2), 0.0);
        EXPECT_EQ(f.derivative(xn + d, 2), 0.0);
    }
    // And for the cubic: outside, the tangent line of the cubic at the end knot.
    const std::vector<double> x = {0.0, 0.5, 1.0, 1.5, 2.0};
    std::vector<double> y;
    for (double xi : x) y.push_back(cubic(xi));
    Function1D c(FunctionSpec::simmSpline(x, y));
    EXPECT_NEAR(c.value(-0.5), cubic(0.0) - 0.5 * cubic1(0.0), 1e-12);
    EXPECT_NEAR(c.value(3.0), cubic(2.0) + 1.0 * cubic1(2.0), 1e-12);
}

TEST(SimmSpline, NaturalCubicSplineTypeUsesTheSameSpline) {
    Function1D a(FunctionSpec::simmSpline(kKneeX, kKneeY));
    Function1D b(FunctionSpec::naturalCubicSpline(kKneeX, kKneeY));
    for (double s = -2.5; s < 2.5; s += 0.173) {
        EXPECT_EQ(a.value(s), b.value(s));
        EXPECT_EQ(a.derivative(s, 1), b.derivative(s, 1));
    }
}

TEST(Function, LinearConstantPolynomialMultiplierAreAnalytic) {
    Function1D lin(FunctionSpec::linear(-2.5, 0.75));
    Function1D con(FunctionSpec::constant(3.25));
    // 2 x^3 - x^2 + 4 x - 7 (highest order first, as OpenSim)
    Function1D poly(FunctionSpec::polynomial({2.0, -1.0, 4.0, -7.0}));
    Function1D mult(
        FunctionSpec::multiplier(FunctionSpec::polynomial({2.0, -1.0, 4.0, -7.0}), -0.5));
    for (double x : {-3.0, -0.4, 0.0, 0.9, 2.2}) {
        EXPECT_DOUBLE_EQ(lin.value(x), -2.5 * x + 0.75);
        EXPECT_EQ(lin.derivative(x, 1), -2.5);
        EXPECT_EQ(lin.derivative(x, 2), 0.0);
        EXPECT_EQ(con.value(x), 3.25);
        EXPECT_EQ(con.derivative(x, 1), 0.0);
        EXPECT_EQ(con.derivative(x, 2), 0.0);
        const double p = 2 * x * x * x - x * x + 4 * x - 7, p1 = 6 * x * x - 2 * x + 4,
                     p2 = 12 * x - 2;
        EXPECT_NEAR(poly.value(x), p, 1e-12);
        EXPECT_NEAR(poly.derivative(x, 1), p1, 1e-12);
        EXPECT_NEAR(poly.derivative(x, 2), p2, 1e-12);
        EXPECT_NEAR(poly.derivative(x, 3), 12.0, 1e-12);
        EXPECT_NEAR(mult.value(x), -0.5 * p, 1e-12);
        EXPECT_NEAR(mult.derivative(x, 1), -0.5 * p1, 1e-12);
        EXPECT_NEAR(mult.derivative(x, 2), -0.5 * p2, 1e-12);
    }
    // A constant polynomial and a polynomial of lower degree than the derivative order.
    Function1D c0(FunctionSpec::polynomial({4.5}));
    EXPECT_EQ(c0.value(1.3), 4.5);
    EXPECT_EQ(c0.derivative(1.3, 1), 0.0);
    Function1D l1(FunctionSpec::polynomial({3.0, 1.0}));
    EXPECT_DOUBLE_EQ(l1.derivative(-8.0, 1), 3.0);
    EXPECT_EQ(l1.derivative(-8.0, 2), 0.0);
}

TEST(Function, MultiplierOfSplineScalesValueAndDerivatives) {
    Function1D s(FunctionSpec::simmSpline(kKneeX, kKneeY));
    Function1D m(FunctionSpec::multiplier(FunctionSpec::simmSpline(kKneeX, kKneeY), 1.7));
    for (double x = -2.0; x < 2.0; x += 0.31) {
        EXPECT_DOUBLE_EQ(m.value(x), 1.7 * s.value(x));
        EXPECT_DOUBLE_EQ(m.derivative(x, 1), 1.7 * s.derivative(x, 1));
        EXPECT_DOUBLE_EQ(m.derivative(x, 2), 1.7 * s.derivative(x, 2));
    }
}

TEST(Function, SimTKAdapterEvaluatesTheSameFunction) {
    std::unique_ptr<SimTK::Function> f(
        makeSimTKFunction(FunctionSpec::simmSpline(kKneeX, kKneeY), 1));
    Function1D ref(FunctionSpec::simmSpline(kKneeX, kKneeY));
    ASSERT_EQ(f->getArgumentSize(), 1);
    for (double x : {-1.9, -0.2, 0.4, 1.8}) {
        SimTK::Vector arg(1, x);
        EXPECT_EQ(f->calcValue(arg), ref.value(x));
        EXPECT_EQ(f->calcDerivative(SimTK::Array_<int>(1, 0), arg), ref.derivative(x, 1));
        EXPECT_EQ(f->calcDerivative(SimTK::Array_<int>(2, 0), arg), ref.derivative(x, 2));
    }
    // A constant axis takes no argument.
    std::unique_ptr<SimTK::Function> c(makeSimTKFunction(FunctionSpec::constant(0.125), 0));
    EXPECT_EQ(c->getArgumentSize(), 0);
    EXPECT_EQ(c->calcValue(SimTK::Vector(0)), 0.125);
}

TEST(Function, BadDerivativeOrderThrows) {
    Function1D f(FunctionSpec::linear(1.0));
    EXPECT_THROW(f.derivative(0.0, 0), std::invalid_argument);
    EXPECT_THROW(f.derivative(0.0, 4), std::invalid_argument);
}

TEST(FunctionValidate, UnsortedKnots) {
    const std::string m = validateMessage(FunctionSpec::simmSpline({0.0, 1.0, 0.5}, {0, 1, 2}));
    EXPECT_CONTAINS(m, "ctx");
    EXPECT_CONTAINS(m, "strictly increasing");
    EXPECT_CONTAINS(m, "x[2]");
    // Repeated knots are not strictly increasing either.
    EXPECT_CONTAINS(validateMessage(FunctionSpec::simmSpline({0.0, 1.0, 1.0}, {0, 1, 2})),
                    "strictly increasing");
    EXPECT_THROW(Function1D(FunctionSpec::simmSpline({0.0, 1.0, 0.5}, {0, 1, 2})),
                 std::invalid_argument);
}

TEST(FunctionValidate, SizeMismatch) {
    const std::string m = validateMessage(FunctionSpec::simmSpline({0.0, 1.0, 2.0}, {0, 1}));
    EXPECT_CONTAINS(m, "3 x values but 2 y values");
}

TEST(FunctionValidate, TooFewPoints) {
    EXPECT_CONTAINS(validateMessage(FunctionSpec::simmSpline({0.0}, {1.0})), "at least 2 points");
    EXPECT_CONTAINS(validateMessage(FunctionSpec::simmSpline({}, {})), "at least 2 points");
}

TEST(FunctionValidate, NonFiniteValues) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_CONTAINS(validateMessage(FunctionSpec::simmSpline({0.0, nan, 2.0}, {0, 1, 2})),
                    "x is not finite");
    EXPECT_CONTAINS(validateMessage(FunctionSpec::simmSpline({0.0, 1.0, 2.0}, {0, inf, 2})),
                    "y is not finite");
    EXPECT_CONTAINS(validateMessage(FunctionSpec::constant(nan)), "value is not finite");
    EXPECT_CONTAINS(validateMessage(FunctionSpec::linear(nan, 0)), "slope is not finite");
    EXPECT_CONTAINS(validateMessage(FunctionSpec::linear(1, nan)), "intercept is not finite");
    EXPECT_CONTAINS(validateMessage(FunctionSpec::polynomial({1.0, nan})),
                    "coefficient is not finite");
    EXPECT_CONTAINS(validateMessage(FunctionSpec::multiplier(FunctionSpec::constant(1), nan)),
                    "scale is not finite");
    // The inner function of a multiplier is validated too.
    EXPECT_CONTAINS(
        validateMessage(FunctionSpec::multiplier(FunctionSpec::simmSpline({0.0}, {0.0}), 2)),
        "at least 2 points");
}

TEST(FunctionValidate, EmptyPolynomialAndMissingInner) {
    EXPECT_CONTAINS(validateMessage(FunctionSpec::polynomial({})), "no coefficients");
    FunctionSpec m = FunctionSpec::multiplier(FunctionSpec::constant(1), 2);
    m.inner.reset();
    EXPECT_CONTAINS(validateMessage(m), "no inner function");
    // Valid functions pass.
    EXPECT_EQ(validateMessage(FunctionSpec::simmSpline(kKneeX, kKneeY)), "");
}
