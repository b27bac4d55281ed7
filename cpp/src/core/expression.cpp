#include "neuromech/core/expression.hpp"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {

// The evaluation stack's size: deeper expressions are refused when parsed.
constexpr int kMaxDepth = 64;

enum OpCode {
    kNumber,
    kVariable,
    kNegate,
    kAdd,
    kSubtract,
    kMultiply,
    kDivide,
    kPower,
    // Functions of one argument.
    kSqrt,
    kExp,
    kLog,
    kSin,
    kCos,
    kSec,
    kCsc,
    kTan,
    kCot,
    kAsin,
    kAcos,
    kAtan,
    kSinh,
    kCosh,
    kTanh,
    kErf,
    kErfc,
    kStep,
    kDelta,
    kSquare,
    kCube,
    kRecip,
    kAbs,
    // Of two.
    kMin,
    kMax,
};

struct FunctionName {
    const char* name;
    int code;
    int arguments;
};

constexpr std::array<FunctionName, 25> kFunctions = {{
    {"sqrt", kSqrt, 1}, {"exp", kExp, 1},     {"log", kLog, 1},     {"sin", kSin, 1},
    {"cos", kCos, 1},   {"sec", kSec, 1},     {"csc", kCsc, 1},     {"tan", kTan, 1},
    {"cot", kCot, 1},   {"asin", kAsin, 1},   {"acos", kAcos, 1},   {"atan", kAtan, 1},
    {"sinh", kSinh, 1}, {"cosh", kCosh, 1},   {"tanh", kTanh, 1},   {"erf", kErf, 1},
    {"erfc", kErfc, 1}, {"step", kStep, 1},   {"delta", kDelta, 1}, {"square", kSquare, 1},
    {"cube", kCube, 1}, {"recip", kRecip, 1}, {"abs", kAbs, 1},     {"min", kMin, 2},
    {"max", kMax, 2},

}};

// Recursive descent over the text, emitting the stack program in postfix order.
class ExpressionParser {
  public:
    ExpressionParser(const std::string& text, const std::vector<std::string>& variables,
                     const std::string& where, std::vector<Expression::Op>& program)
        : s_(text), vars_(variables), where_(where), out_(program) {}

    void parse() {
        expression();
        skip();
        if (i_ < s_.size()) error("unexpected '" + std::string(1, s_[i_]) + "'");
        if (out_.empty()) error("it is empty");
    }

  private:
    [[noreturn]] void error(const std::string& what) const {
        fail(where_.empty() ? "" : where_ + ": ", "expression '", s_, "': ", what, " at character ",
             i_ + 1);
    }
    void skip() {
        while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    bool accept(char c) {
        skip();
        if (i_ < s_.size() && s_[i_] == c) {
            ++i_;
            return true;
        }
        return false;
    }
    void emit(int code, double value = 0.0, int index = 0, int pops = 0, int pushes = 1) {
        out_.push_back(Expression::Op{code, value, index});
        depth_ += pushes - pops;
        if (depth_ > kMaxDepth)
            error("it nests deeper than " + std::to_string(kMaxDepth) + " operands");
    }
    // expression := term (('+' | '-') term)*
    void expression() {
        term();
        for (;;) {
            if (accept('+'))
                term(), emit(kAdd, 0, 0, 2);
            else if (accept('-'))
                term(), emit(kSubtract, 0, 0, 2);
            else
                return;
        }
    }
    // term := unary (('*' | '/') unary)*
    void term() {
        unary();
        for (;;) {
            if (accept('*'))
                unary(), emit(kMultiply, 0, 0, 2);
            else if (accept('/'))
                unary(), emit(kDivide, 0, 0, 2);
            else
                return;
        }
    }
    // unary := '-' unary | power   (so -q^2 is -(q^2))
    void unary() {
        if (accept('-')) {
            unary();
            emit(kNegate, 0, 0, 1);
        } else {
            power();
        }
    }
    // power := primary ('^' unary)?   (right-associative; the exponent may be negated)
    void power() {
        primary();
        if (accept('^')) {
            unary();
            emit(kPower, 0, 0, 2);
        }
    }
    // primary := number | name | name '(' arguments ')' | '(' expression ')'
    void primary() {
        skip();
        if (i_ >= s_.size()) error("an operand is missing");
        const char c = s_[i_];
        if (c == '(') {
            ++i_;
            expression();
            if (!accept(')')) error("')' expected");
            return;
        }
        if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
            const char* start = s_.c_str() + i_;
            char* end = nullptr;
            const double v = std::strtod(start, &end);
            if (end == start) error("a number expected");
            i_ += static_cast<size_t>(end - start);
            emit(kNumber, v);
            return;
        }
        if (!(std::isalpha(static_cast<unsigned char>(c)) || c == '_'))
            error("unexpected '" + std::string(1, c) + "'");
        const size_t start = i_;
        while (i_ < s_.size() &&
               (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
            ++i_;
        const std::string name = s_.substr(start, i_ - start);
        if (accept('(')) {
            for (const FunctionName& f : kFunctions) {
                if (name != f.name) continue;
                for (int a = 0; a < f.arguments; ++a) {
                    if (a > 0 && !accept(','))
                        error(name + " takes " + std::to_string(f.arguments) + " arguments");
                    expression();
                }
                if (!accept(')'))
                    error(name + " takes " + std::to_string(f.arguments) + " argument" +
                          (f.arguments > 1 ? "s" : "") + "; ')' expected");
                emit(f.code, 0, 0, f.arguments);
                return;
            }
            i_ = start;
            error("unknown function '" + name + "'");
        }
        for (size_t k = 0; k < vars_.size(); ++k) {
            if (name != vars_[k]) continue;
            emit(kVariable, 0, static_cast<int>(k));
            return;
        }
        std::string known;
        for (const std::string& v : vars_) known += (known.empty() ? "" : ", ") + v;
        i_ = start;
        error("unknown variable '" + name + "' (the variables are " + known + ")");
    }

    const std::string& s_;
    const std::vector<std::string>& vars_;
    const std::string& where_;
    std::vector<Expression::Op>& out_;
    size_t i_ = 0;
    int depth_ = 0;
};

double apply1(int code, double x) {
    switch (code) {
        case kNegate:
            return -x;
        case kSqrt:
            return std::sqrt(x);
        case kExp:
            return std::exp(x);
        case kLog:
            return std::log(x);
        case kSin:
            return std::sin(x);
        case kCos:
            return std::cos(x);
        case kSec:
            return 1.0 / std::cos(x);
        case kCsc:
            return 1.0 / std::sin(x);
        case kTan:
            return std::tan(x);
        case kCot:
            return 1.0 / std::tan(x);
        case kAsin:
            return std::asin(x);
        case kAcos:
            return std::acos(x);
        case kAtan:
            return std::atan(x);
        case kSinh:
            return std::sinh(x);
        case kCosh:
            return std::cosh(x);
        case kTanh:
            return std::tanh(x);
        case kErf:
            return std::erf(x);
        case kErfc:
            return std::erfc(x);
        case kStep:
            return x >= 0.0 ? 1.0 : 0.0;
        case kDelta:
            return x == 0.0 ? 1.0 : 0.0;
        case kSquare:
            return x * x;
        case kCube:
            return x * x * x;
        case kRecip:
            return 1.0 / x;
        case kAbs:
            return std::abs(x);
        default:
            return std::nan("");  // not a function of one argument (the parser emits none)
    }
}

double apply2(int code, double a, double b) {
    switch (code) {
        case kAdd:
            return a + b;
        case kSubtract:
            return a - b;
        case kMultiply:
            return a * b;
        case kDivide:
            return a / b;
        case kPower:
            return std::pow(a, b);
        case kMin:
            return std::fmin(a, b);
        default:
            return std::fmax(a, b);  // kMax
    }
}

}  // namespace

Expression::Expression(const std::string& text, std::vector<std::string> variables,
                       const std::string& where)
    : text_(text), variables_(std::move(variables)) {
    ExpressionParser(text_, variables_, where, program_).parse();
}

double Expression::evaluate(const double* values) const {
    std::array<double, kMaxDepth> stack;
    int n = 0;
    for (const Op& op : program_) {
        switch (op.code) {
            case kNumber:
                stack[n++] = op.value;
                break;
            case kVariable:
                stack[n++] = values[op.index];
                break;
            default:
                if ((op.code >= kAdd && op.code <= kPower) || op.code >= kMin) {
                    --n;
                    stack[n - 1] = apply2(op.code, stack[n - 1], stack[n]);
                } else {
                    stack[n - 1] = apply1(op.code, stack[n - 1]);
                }
        }
    }
    return stack[0];
}

}  // namespace neuromech
