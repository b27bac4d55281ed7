#include "neuromech/multibody/function.hpp"

#include <SimTKcommon.h>

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

FunctionSpec FunctionSpec::constant(double v) {
    FunctionSpec f;
    f.type = Type::Constant;
    f.value = v;
    return f;
}
FunctionSpec FunctionSpec::linear(double slope, double intercept) {
    FunctionSpec f;
    f.type = Type::Linear;
    f.slope = slope;
    f.intercept = intercept;
    return f;
}
FunctionSpec FunctionSpec::simmSpline(std::vector<double> x, std::vector<double> y) {
    FunctionSpec f;
    f.type = Type::SimmSpline;
    f.x = std::move(x);
    f.y = std::move(y);
    return f;
}
FunctionSpec FunctionSpec::naturalCubicSpline(std::vector<double> x, std::vector<double> y) {
    FunctionSpec f = simmSpline(std::move(x), std::move(y));
    f.type = Type::NaturalCubicSpline;
    return f;
}
FunctionSpec FunctionSpec::polynomial(std::vector<double> coeffs) {
    FunctionSpec f;
    f.type = Type::Polynomial;
    f.coeffs = std::move(coeffs);
    return f;
}
FunctionSpec FunctionSpec::multiplier(FunctionSpec inner, double scale) {
    FunctionSpec f;
    f.type = Type::Multiplier;
    f.scale = scale;
    f.inner = std::make_shared<FunctionSpec>(std::move(inner));
    return f;
}

const char* FunctionSpec::typeName() const {
    switch (type) {
        case Type::Constant:
            return "Constant";
        case Type::Linear:
            return "LinearFunction";
        case Type::SimmSpline:
            return "SimmSpline";
        case Type::NaturalCubicSpline:
            return "NaturalCubicSpline";
        case Type::Polynomial:
            return "PolynomialFunction";
        case Type::Multiplier:
            return "MultiplierFunction";
    }
    return "?";
}

void FunctionSpec::validate(const std::string& context) const {
    auto finite = [&](double v, const char* what) {
        if (!std::isfinite(v))
            fail(context, ": ", typeName(), " ", what, " is not finite (", v, ")");
    };
    switch (type) {
        case Type::Constant:
            finite(value, "value");
            break;
        case Type::Linear:
            finite(slope, "slope");
            finite(intercept, "intercept");
            break;
        case Type::SimmSpline:
        case Type::NaturalCubicSpline:
            if (x.size() != y.size())
                fail(context, ": ", typeName(), " has ", x.size(), " x values but ", y.size(),
                     " y values; expected equal counts");
            if (x.size() < 2)
                fail(context, ": ", typeName(), " needs at least 2 points, found ", x.size());
            for (size_t i = 0; i < x.size(); ++i) {
                finite(x[i], "x");
                finite(y[i], "y");
                if (i > 0 && !(x[i] > x[i - 1]))
                    fail(context, ": ", typeName(), " x values must be strictly increasing; x[", i,
                         "] = ", x[i], " <= x[", i - 1, "] = ", x[i - 1]);
            }
            break;
        case Type::Polynomial:
            if (coeffs.empty()) fail(context, ": PolynomialFunction has no coefficients");
            for (double c : coeffs) finite(c, "coefficient");
            break;
        case Type::Multiplier:
            finite(scale, "scale");
            if (!inner) fail(context, ": MultiplierFunction has no inner function");
            inner->validate(context);
            break;
    }
}

namespace {
// Forsythe, Malcolm & Moler (1977) cubic spline with end conditions from third divided
// differences; the spline used by SIMM and OpenSim's SimmSpline (Delp & Loan 1995).
void fitFmmSpline(const std::vector<double>& x, const std::vector<double>& y,
                  std::vector<double>& b, std::vector<double>& c, std::vector<double>& d) {
    const double tiny = 1e-7;  // OpenSim's TINY_NUMBER guard on interval widths
    const int n = static_cast<int>(x.size());
    b.assign(n, 0.0);
    c.assign(n, 0.0);
    d.assign(n, 0.0);
    auto h = [&](int i, int j) { return std::max(tiny, x[i] - x[j]); };
    if (n == 2) {
        b[0] = b[1] = (y[1] - y[0]) / h(1, 0);
        return;
    }
    const int nm1 = n - 1, nm2 = n - 2;
    // Tridiagonal system: b diagonal, d off-diagonal, c right-hand side.
    d[0] = h(1, 0);
    c[1] = (y[1] - y[0]) / d[0];
    for (int i = 1; i < nm1; ++i) {
        d[i] = h(i + 1, i);
        b[i] = 2.0 * (d[i - 1] + d[i]);
        c[i + 1] = (y[i + 1] - y[i]) / d[i];
        c[i] = c[i + 1] - c[i];
    }
    // End conditions: third derivatives at both ends match divided differences.
    b[0] = -d[0];
    b[nm1] = -d[nm2];
    c[0] = 0.0;
    c[nm1] = 0.0;
    if (n > 3) {
        c[0] = c[2] / h(3, 1) - c[1] / h(2, 0);
        c[nm1] = c[nm2] / h(nm1, n - 3) - c[n - 3] / h(nm2, n - 4);
        c[0] = c[0] * d[0] * d[0] / h(3, 0);
        c[nm1] = -c[nm1] * d[nm2] * d[nm2] / h(nm1, n - 4);
    }
    // Forward elimination and back substitution.
    for (int i = 1; i < n; ++i) {
        const double t = d[i - 1] / b[i - 1];
        b[i] -= t * d[i - 1];
        c[i] -= t * c[i - 1];
    }
    c[nm1] /= b[nm1];
    for (int i = nm2; i >= 0; --i) c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
    // Polynomial coefficients per interval: y + b dx + c dx^2 + d dx^3.
    b[nm1] = (y[nm1] - y[nm2]) / d[nm2] + d[nm2] * (c[nm2] + 2.0 * c[nm1]);
    for (int i = 0; i < nm1; ++i) {
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
        d[i] = (c[i + 1] - c[i]) / d[i];
        c[i] *= 3.0;
    }
    c[nm1] *= 3.0;
    d[nm1] = d[nm2];
}
}  // namespace

Function1D::Function1D(const FunctionSpec& spec) : type_(spec.type) {
    spec.validate("function");
    switch (spec.type) {
        case FunctionSpec::Type::Constant:
            a_ = spec.value;
            break;
        case FunctionSpec::Type::Linear:
            a_ = spec.slope;
            b_ = spec.intercept;
            break;
        case FunctionSpec::Type::SimmSpline:
        case FunctionSpec::Type::NaturalCubicSpline:
            x_ = spec.x;
            y_ = spec.y;
            fitFmmSpline(x_, y_, b1_, c_, d_);
            break;
        case FunctionSpec::Type::Polynomial:
            coeffs_ = spec.coeffs;
            break;
        case FunctionSpec::Type::Multiplier:
            a_ = spec.scale;
            inner_ = std::make_shared<Function1D>(*spec.inner);
            break;
    }
}

double Function1D::splineValue(double x, int order) const {
    const int n = static_cast<int>(x_.size());
    const double roundoff = 2e-13;  // OpenSim's ROUNDOFF_ERROR for end-point snapping
    // Linear extrapolation outside the knots, as SIMM does.
    if (x < x_[0]) return order == 0 ? y_[0] + (x - x_[0]) * b1_[0] : (order == 1 ? b1_[0] : 0.0);
    if (x > x_[n - 1])
        return order == 0 ? y_[n - 1] + (x - x_[n - 1]) * b1_[n - 1]
                          : (order == 1 ? b1_[n - 1] : 0.0);
    int k = 0;
    if (std::abs(x - x_[0]) <= roundoff) {
        if (order == 0) return y_[0];
        if (order == 1) return b1_[0];
        if (order == 2) return 2.0 * c_[0];
    } else if (std::abs(x - x_[n - 1]) <= roundoff) {
        if (order == 0) return y_[n - 1];
        if (order == 1) return b1_[n - 1];
        if (order == 2) return 2.0 * c_[n - 1];
        k = n - 1;
    } else if (n >= 3) {
        // Binary search for the interval [x_k, x_k+1] holding x.
        int lo = 0, hi = n;
        while (true) {
            k = (lo + hi) / 2;
            if (x < x_[k])
                hi = k;
            else if (x > x_[k + 1])
                lo = k;
            else
                break;
        }
    }
    const double dx = x - x_[k];
    switch (order) {
        case 0:
            return y_[k] + dx * (b1_[k] + dx * (c_[k] + dx * d_[k]));
        case 1:
            return b1_[k] + dx * (2.0 * c_[k] + 3.0 * dx * d_[k]);
        case 2:
            return 2.0 * c_[k] + 6.0 * dx * d_[k];
        default:
            return 6.0 * d_[k];
    }
}

void Function1D::splineEvaluate(double x, double out[3]) const {
    // The branches of splineValue(), evaluated once for orders 0, 1 and 2.
    const int n = static_cast<int>(x_.size());
    const double roundoff = 2e-13;
    if (x < x_[0]) {
        out[0] = y_[0] + (x - x_[0]) * b1_[0];
        out[1] = b1_[0];
        out[2] = 0.0;
        return;
    }
    if (x > x_[n - 1]) {
        out[0] = y_[n - 1] + (x - x_[n - 1]) * b1_[n - 1];
        out[1] = b1_[n - 1];
        out[2] = 0.0;
        return;
    }
    int k = 0;
    if (std::abs(x - x_[0]) <= roundoff) {
        out[0] = y_[0];
        out[1] = b1_[0];
        out[2] = 2.0 * c_[0];
        return;
    } else if (std::abs(x - x_[n - 1]) <= roundoff) {
        out[0] = y_[n - 1];
        out[1] = b1_[n - 1];
        out[2] = 2.0 * c_[n - 1];
        return;
    } else if (n >= 3) {
        int lo = 0, hi = n;
        while (true) {
            k = (lo + hi) / 2;
            if (x < x_[k])
                hi = k;
            else if (x > x_[k + 1])
                lo = k;
            else
                break;
        }
    }
    const double dx = x - x_[k];
    out[0] = y_[k] + dx * (b1_[k] + dx * (c_[k] + dx * d_[k]));
    out[1] = b1_[k] + dx * (2.0 * c_[k] + 3.0 * dx * d_[k]);
    out[2] = 2.0 * c_[k] + 6.0 * dx * d_[k];
}

void Function1D::evaluate(double x, double out[3]) const {
    switch (type_) {
        case FunctionSpec::Type::Constant:
            out[0] = a_;
            out[1] = out[2] = 0.0;
            return;
        case FunctionSpec::Type::Linear:
            out[0] = a_ * x + b_;
            out[1] = a_;
            out[2] = 0.0;
            return;
        case FunctionSpec::Type::SimmSpline:
        case FunctionSpec::Type::NaturalCubicSpline:
            splineEvaluate(x, out);
            return;
        case FunctionSpec::Type::Polynomial:
            out[0] = value(x);
            out[1] = derivative(x, 1);
            out[2] = derivative(x, 2);
            return;
        case FunctionSpec::Type::Multiplier:
            inner_->evaluate(x, out);
            for (int i = 0; i < 3; ++i) out[i] *= a_;
            return;
    }
    out[0] = out[1] = out[2] = 0.0;
}

double Function1D::value(double x) const {
    switch (type_) {
        case FunctionSpec::Type::Constant:
            return a_;
        case FunctionSpec::Type::Linear:
            return a_ * x + b_;
        case FunctionSpec::Type::SimmSpline:
        case FunctionSpec::Type::NaturalCubicSpline:
            return splineValue(x, 0);
        case FunctionSpec::Type::Polynomial: {
            double v = 0.0;
            for (double c : coeffs_) v = v * x + c;
            return v;
        }
        case FunctionSpec::Type::Multiplier:
            return a_ * inner_->value(x);
    }
    return 0.0;
}

double Function1D::derivative(double x, int order) const {
    if (order < 1 || order > 3) fail("derivative order must be 1, 2 or 3, got ", order);
    switch (type_) {
        case FunctionSpec::Type::Constant:
            return 0.0;
        case FunctionSpec::Type::Linear:
            return order == 1 ? a_ : 0.0;
        case FunctionSpec::Type::SimmSpline:
        case FunctionSpec::Type::NaturalCubicSpline:
            return splineValue(x, order);
        case FunctionSpec::Type::Polynomial: {
            // Differentiate the coefficient list `order` times, then Horner.
            const int deg = static_cast<int>(coeffs_.size()) - 1;
            double v = 0.0;
            for (int i = 0; i <= deg - order; ++i) {
                const int p = deg - i;
                double f = 1.0;
                for (int k = 0; k < order; ++k) f *= (p - k);
                v = v * x + coeffs_[i] * f;
            }
            return v;
        }
        case FunctionSpec::Type::Multiplier:
            return a_ * inner_->derivative(x, order);
    }
    return 0.0;
}

namespace {
// Adapts a Function1D to Simbody's Function interface (argument 0 is the coordinate).
class SimTKAdapter : public SimTK::Function {
  public:
    SimTKAdapter(const FunctionSpec& spec, int nargs) : f_(spec), nargs_(nargs) {}
    double calcValue(const SimTK::Vector& x) const override {
        return f_.value(nargs_ ? x[0] : 0.0);
    }
    double calcDerivative(const SimTK::Array_<int>& comps, const SimTK::Vector& x) const override {
        for (int c : comps)
            if (c != 0) return 0.0;
        return f_.derivative(x[0], static_cast<int>(comps.size()));
    }
    int getArgumentSize() const override { return nargs_; }
    int getMaxDerivativeOrder() const override { return 3; }

  private:
    Function1D f_;
    int nargs_;
};
}  // namespace

SimTK::Function* makeSimTKFunction(const FunctionSpec& spec, int nargs) {
    return new SimTKAdapter(spec, nargs);
}

}  // namespace neuromech
