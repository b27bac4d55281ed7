#pragma once
/// @file function.hpp
/// Scalar functions of one or more coordinates used by OpenSim's CustomJoint TransformAxis,
/// MovingPathPoint and CoordinateCouplerConstraint: Constant, LinearFunction, SimmSpline,
/// NaturalCubicSpline, PolynomialFunction, MultiplierFunction. Pure value types: evaluation has no
/// side effects.
#include <memory>
#include <string>
#include <vector>

namespace SimTK {
template <class T>
class Function_;
typedef Function_<double> Function;
}  // namespace SimTK

namespace neuromech {

/// A function f(x) of one argument (or, for Constant, of any number).
/// Units follow the use: radians or meters in, radians or meters out.
struct FunctionSpec {
    enum class Type { Constant, Linear, SimmSpline, NaturalCubicSpline, Polynomial, Multiplier };
    Type type = Type::Constant;
    double value = 0.0;                   ///< Constant: the value.
    double slope = 1.0;                   ///< Linear: f = slope*x + intercept.
    double intercept = 0.0;               ///< Linear.
    std::vector<double> x, y;             ///< Splines: knots (strictly increasing) and values.
    std::vector<double> coeffs;           ///< Polynomial: highest order first (as OpenSim).
    double scale = 1.0;                   ///< Multiplier: f = scale * inner(x).
    std::shared_ptr<FunctionSpec> inner;  ///< Multiplier: the wrapped function.

    static FunctionSpec constant(double v);
    static FunctionSpec linear(double slope, double intercept = 0.0);
    static FunctionSpec simmSpline(std::vector<double> x, std::vector<double> y);
    static FunctionSpec naturalCubicSpline(std::vector<double> x, std::vector<double> y);
    static FunctionSpec polynomial(std::vector<double> coeffs);
    static FunctionSpec multiplier(FunctionSpec inner, double scale);

    /// Throws std::invalid_argument (naming `context`) if the parameters are unusable.
    void validate(const std::string& context) const;
    /// Short type name as in OpenSim ("SimmSpline", ...).
    const char* typeName() const;
};

/// A compiled, fast evaluator of a FunctionSpec (spline coefficients precomputed).
class Function1D {
  public:
    Function1D() = default;
    explicit Function1D(const FunctionSpec& spec);
    /// f(x).
    double value(double x) const;
    /// d^order f / dx^order for order 1 or 2 (order 3 for splines is piecewise constant).
    double derivative(double x, int order) const;
    /// f(x), f'(x) and f''(x) into out[0..2], with one interval search for splines; the same
    /// numbers as value() and derivative() (the kernels of rigid_body_tree.hpp use it).
    void evaluate(double x, double out[3]) const;

  private:
    FunctionSpec::Type type_ = FunctionSpec::Type::Constant;
    double a_ = 0.0, b_ = 0.0;                // constant value / slope,intercept / multiplier scale
    std::vector<double> x_, y_, b1_, c_, d_;  // spline knots and cubic coefficients per interval
    std::vector<double> coeffs_;
    std::shared_ptr<Function1D> inner_;
    double splineValue(double x, int order) const;
    void splineEvaluate(double x, double out[3]) const;
};

/// Creates a Simbody function (argument size `nargs`, using the first argument only) for use in a
/// MobilizedBody::FunctionBased or a coupler constraint. Caller owns the result.
SimTK::Function* makeSimTKFunction(const FunctionSpec& spec, int nargs = 1);

}  // namespace neuromech
