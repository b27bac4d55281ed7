#include "neuromech/core/smoothing_spline.hpp"

#include <SimTKmath.h>

#include "neuromech/core/error.hpp"

namespace neuromech {

struct SmoothingSpline::Impl {
    std::vector<SimTK::Spline> splines;
    int degree = 5;
};

SmoothingSpline::SmoothingSpline(int degree, const Eigen::VectorXd& x, const Eigen::MatrixXd& y,
                                 double errorVariance)
    : impl_(std::make_unique<Impl>()) {
    if (degree != 1 && degree != 3 && degree != 5 && degree != 7)
        fail("SmoothingSpline: degree must be 1, 3, 5 or 7, got ", degree);
    const int n = static_cast<int>(x.size());
    if (y.rows() != n) fail("SmoothingSpline: ", n, " abscissae but ", y.rows(), " rows of values");
    if (n <= degree)
        fail("SmoothingSpline: degree ", degree, " needs more than ", degree, " samples, got ", n);
    for (int i = 1; i < n; ++i)
        if (!(x[i] > x[i - 1]))
            fail("SmoothingSpline: abscissae must increase strictly; x[", i, "] = ", x[i],
                 " after ", x[i - 1]);
    if (!y.allFinite()) fail("SmoothingSpline: the values contain NaN or infinity");
    impl_->degree = degree;
    SimTK::Vector sx(n);
    for (int i = 0; i < n; ++i) sx[i] = x[i];
    for (int j = 0; j < y.cols(); ++j) {
        SimTK::Vector sy(n);
        for (int i = 0; i < n; ++i) sy[i] = y(i, j);
        auto fitter = errorVariance < 0 ? SimTK::SplineFitter<double>::fitFromGCV(degree, sx, sy)
                                        : SimTK::SplineFitter<double>::fitFromErrorVariance(
                                              degree, sx, sy, errorVariance);
        impl_->splines.push_back(fitter.getSpline());
    }
}

SmoothingSpline::~SmoothingSpline() = default;
SmoothingSpline::SmoothingSpline(SmoothingSpline&&) noexcept = default;

int SmoothingSpline::numColumns() const { return static_cast<int>(impl_->splines.size()); }

void SmoothingSpline::evaluate(double x, int order, Eigen::Ref<Eigen::VectorXd> out) const {
    checkSize("out", out.size(), numColumns());
    if (order < 0 || order > impl_->degree)
        fail("SmoothingSpline::evaluate: order must be 0..", impl_->degree, ", got ", order);
    SimTK::Vector arg(1, x);
    SimTK::Array_<int> comps(order, 0);
    for (int j = 0; j < numColumns(); ++j)
        out[j] = order == 0 ? impl_->splines[j].calcValue(arg)
                            : impl_->splines[j].calcDerivative(comps, arg);
}

}  // namespace neuromech
