#pragma once
/// @file expression.hpp
/// A compiled arithmetic expression of named variables, in the syntax of the Lepton expressions
/// OpenSim's ExpressionBasedCoordinateForce reads (Eastman, Lepton, part of OpenMM and Simbody):
/// numbers (1, .5, 2e-3), variables, + - * / ^ (power, right-associative: 2^2^q = 2^(2^q)),
/// unary minus (below ^: -q^2 = -(q^2)), parentheses, and the functions OpenSim 4.6's Lepton
/// knows: sqrt exp log sin cos sec csc tan cot asin acos atan sinh cosh tanh erf erfc step delta
/// square cube recip abs (one argument) and min max (two). step(x) is 1 for x >= 0, delta(x) is
/// 1 for x == 0. Evaluation is a stack program: no allocation.
#include <string>
#include <vector>

namespace neuromech {

/// A parsed expression; immutable and cheap to evaluate from several threads.
class Expression {
  public:
    /// Parses `text` over `variables` (their names; values are passed in this order to
    /// evaluate). Throws std::invalid_argument "<where>: expression '<text>': <problem> at
    /// character <k>" for a syntax error, an unknown name or function, or a wrong number of
    /// arguments.
    Expression(const std::string& text, std::vector<std::string> variables,
               const std::string& where = "");
    /// The value at `values` (one per variable, in the constructor's order).
    double evaluate(const double* values) const;
    /// The expression as given.
    const std::string& text() const { return text_; }
    const std::vector<std::string>& variables() const { return variables_; }

    /// One instruction of the stack program (exposed for the parser in expression.cpp).
    struct Op {
        int code = 0;        ///< what it does (expression.cpp's OpCode)
        double value = 0.0;  ///< the constant of a number
        int index = 0;       ///< the variable of a variable load
    };

  private:
    std::string text_;
    std::vector<std::string> variables_;
    std::vector<Op> program_;
};

}  // namespace neuromech
