// Tests of expression.hpp: Lepton-syntax expressions against the same arithmetic written in C++
// (precedence, associativity, every function), the parser's messages (with the character), and
// an evaluation that allocates nothing. OpenSim's own evaluation of such expressions is compared
// in tests/python/test_inverse_dynamics_opensim.py (ExpressionBasedCoordinateForce).
#include <gtest/gtest.h>

#include <cmath>

#include "../allocation_counter.hpp"
#include "../test_support.hpp"
#include "neuromech/core/expression.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

double eval(const std::string& text, double q = 0.7, double qdot = -1.3) {
    const double x[2] = {q, qdot};
    return Expression(text, {"q", "qdot"}).evaluate(x);
}

}  // namespace

TEST(Expression, ArithmeticFollowsLeptonsPrecedence) {
    const double q = 0.7, v = -1.3;
    EXPECT_DOUBLE_EQ(eval("1 + 2*3"), 7.0);
    EXPECT_DOUBLE_EQ(eval("(1 + 2)*3"), 9.0);
    EXPECT_DOUBLE_EQ(eval("8/4/2"), 1.0);  // left-associative
    EXPECT_DOUBLE_EQ(eval("8-4-2"), 2.0);
    EXPECT_DOUBLE_EQ(eval("2^3^2"), 512.0);  // right-associative
    EXPECT_DOUBLE_EQ(eval("-q^2"), -q * q);  // unary minus below the power
    EXPECT_DOUBLE_EQ(eval("q^-2"), 1.0 / (q * q));
    EXPECT_DOUBLE_EQ(eval("--q"), q);
    EXPECT_DOUBLE_EQ(eval("2*-q"), -2 * q);
    EXPECT_DOUBLE_EQ(eval("-10*(q-0.5) - 0.1*qdot"), -10 * (q - 0.5) - 0.1 * v);
    EXPECT_DOUBLE_EQ(eval(" 1.5e-2 * qdot + .5 "), 1.5e-2 * v + 0.5);
    EXPECT_DOUBLE_EQ(eval("3E2"), 300.0);
}

TEST(Expression, FunctionsMatchTheirDefinitions) {
    const double q = 0.7, v = -1.3;
    EXPECT_DOUBLE_EQ(eval("sqrt(q)"), std::sqrt(q));
    EXPECT_DOUBLE_EQ(eval("exp(q)+log(q)"), std::exp(q) + std::log(q));
    EXPECT_DOUBLE_EQ(eval("sin(q)*cos(qdot)"), std::sin(q) * std::cos(v));
    EXPECT_DOUBLE_EQ(eval("sec(q)"), 1 / std::cos(q));
    EXPECT_DOUBLE_EQ(eval("csc(q)"), 1 / std::sin(q));
    EXPECT_DOUBLE_EQ(eval("tan(q)+cot(q)"), std::tan(q) + 1 / std::tan(q));
    EXPECT_DOUBLE_EQ(eval("asin(q)+acos(q)+atan(qdot)"),
                     std::asin(q) + std::acos(q) + std::atan(v));
    EXPECT_DOUBLE_EQ(eval("sinh(q)+cosh(q)+tanh(qdot)"),
                     std::sinh(q) + std::cosh(q) + std::tanh(v));
    EXPECT_DOUBLE_EQ(eval("erf(q)+erfc(qdot)"), std::erf(q) + std::erfc(v));
    EXPECT_EQ(eval("step(q)"), 1.0);
    EXPECT_EQ(eval("step(qdot)"), 0.0);
    EXPECT_EQ(eval("step(0)"), 1.0);
    EXPECT_EQ(eval("delta(0)") + eval("delta(q)"), 1.0);
    EXPECT_DOUBLE_EQ(eval("square(qdot)+cube(q)+recip(q)"), v * v + q * q * q + 1 / q);
    EXPECT_DOUBLE_EQ(eval("abs(qdot)"), 1.3);
    EXPECT_DOUBLE_EQ(eval("min(q, qdot) + max(q, qdot)"), v + q);
    // A smooth limit moment of the kind passive joint models use.
    EXPECT_DOUBLE_EQ(eval("-2*exp(5*(q-0.5)) + 3*exp(-5*(q+0.2)) - 0.5*qdot"),
                     -2 * std::exp(5 * (q - 0.5)) + 3 * std::exp(-5 * (q + 0.2)) - 0.5 * v);
}

TEST(Expression, ErrorsNameTheCharacterAndTheProblem) {
    const auto msg = [](const std::string& text) {
        return thrownMessage<std::invalid_argument>([&] {
            Expression(text, {"q", "qdot"}, "m.osim:7: ExpressionBasedCoordinateForce 'f'");
        });
    };
    EXPECT_EQ(msg("2*x"),
              "m.osim:7: ExpressionBasedCoordinateForce 'f': expression '2*x': unknown variable "
              "'x' (the variables are q, qdot) at character 3");
    EXPECT_CONTAINS(msg("foo(q)"), "unknown function 'foo' at character 1");
    // Functions OpenSim 4.6's Lepton does not know are refused as it refuses them.
    for (const char* f : {"floor(q)", "ceil(q)", "atan2(q, 1)", "select(q, 1, 2)"})
        EXPECT_CONTAINS(msg(f), "unknown function") << f;
    EXPECT_CONTAINS(msg("(q+1"), "')' expected at character 5");
    EXPECT_CONTAINS(msg("q+"), "an operand is missing at character 3");
    EXPECT_CONTAINS(msg("q q"), "unexpected 'q' at character 3");
    EXPECT_CONTAINS(msg("min(q)"), "min takes 2 arguments");
    EXPECT_CONTAINS(msg("sin(q, 1)"), "sin takes 1 argument; ')' expected");
    EXPECT_CONTAINS(msg(""), "an operand is missing at character 1");
    EXPECT_CONTAINS(msg("q # 2"), "unexpected '#'");
    std::string deep;
    for (int i = 0; i < 70; ++i) deep += "1+(";
    deep += "1";
    for (int i = 0; i < 70; ++i) deep += ")";
    EXPECT_CONTAINS(msg(deep), "nests deeper than 64 operands");
}

TEST(Expression, EvaluationAllocatesNothing) {
    const Expression e("-2*exp(5*(q-0.5)) + step(qdot)*qdot^2 - max(-qdot, 0) - min(q, 1)",
                       {"q", "qdot"});
    const double x[2] = {0.4, 0.9};
    double sum = e.evaluate(x);
    startAllocationCount();
    for (int k = 0; k < 100; ++k) sum += e.evaluate(x);
    EXPECT_EQ(stopAllocationCount(), 0);
    EXPECT_TRUE(std::isfinite(sum));
}
