#include "neuromech/core/natural_cubic_spline.hpp"

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

NaturalCubicSpline::NaturalCubicSpline(const Eigen::VectorXd& x, const Eigen::MatrixXd& y)
    : x_(x), y_(y) {
    const int n = static_cast<int>(x.size());
    if (n < 2) fail("NaturalCubicSpline needs at least 2 samples, got ", n);
    if (y.rows() != n)
        fail("NaturalCubicSpline: ", n, " abscissae but ", y.rows(), " rows of values");
    for (int i = 1; i < n; ++i)
        if (!(x[i] > x[i - 1]))
            fail("NaturalCubicSpline: abscissae must increase strictly; x[", i, "] = ", x[i],
                 " after ", x[i - 1]);
    m_.setZero(n, y.cols());
    if (n == 2) return;
    // Tridiagonal system for interior second derivatives (Thomas algorithm), natural ends.
    Eigen::VectorXd c(n), d(n);
    Eigen::MatrixXd r(n, y.cols());
    for (int i = 1; i < n - 1; ++i) {
        const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
        const double a = h0 / 6.0, b = (h0 + h1) / 3.0, cc = h1 / 6.0;
        r.row(i) = (y.row(i + 1) - y.row(i)) / h1 - (y.row(i) - y.row(i - 1)) / h0;
        const double denom = b - (i > 1 ? a * c[i - 1] : 0.0);
        c[i] = cc / denom;
        if (i > 1) r.row(i) -= a * r.row(i - 1);
        r.row(i) /= denom;
        d[i] = denom;
    }
    m_.row(n - 2) = r.row(n - 2);
    for (int i = n - 3; i >= 1; --i) m_.row(i) = r.row(i) - c[i] * m_.row(i + 1);
}

void NaturalCubicSpline::evaluate(double x, int order, Eigen::Ref<Eigen::VectorXd> out) const {
    const int n = static_cast<int>(x_.size());
    if (out.size() != y_.cols())
        fail("NaturalCubicSpline::evaluate: out has size ", out.size(), ", expected ", y_.cols());
    auto slopeAt = [&](int k, double t) {  // derivative inside interval k at t in [0, h]
        const double h = x_[k + 1] - x_[k];
        return Eigen::VectorXd((y_.row(k + 1) - y_.row(k)).transpose() / h -
                               h / 6.0 * (2.0 * m_.row(k) + m_.row(k + 1)).transpose() +
                               t * m_.row(k).transpose() +
                               t * t / (2.0 * h) * (m_.row(k + 1) - m_.row(k)).transpose());
    };
    if (x < x_[0] || x > x_[n - 1]) {
        const bool low = x < x_[0];
        const int k = low ? 0 : n - 2;
        const double h = x_[k + 1] - x_[k];
        const Eigen::VectorXd s = slopeAt(k, low ? 0.0 : h);
        const double dx = x - (low ? x_[0] : x_[n - 1]);
        if (order == 0)
            out = (low ? y_.row(0) : y_.row(n - 1)).transpose() + dx * s;
        else if (order == 1)
            out = s;
        else
            out.setZero();
        return;
    }
    int k = static_cast<int>(std::upper_bound(x_.data(), x_.data() + n, x) - x_.data()) - 1;
    k = std::clamp(k, 0, n - 2);
    const double h = x_[k + 1] - x_[k], a = (x_[k + 1] - x) / h, b = (x - x_[k]) / h;
    switch (order) {
        case 0:
            out = (a * y_.row(k) + b * y_.row(k + 1) +
                   ((a * a * a - a) * m_.row(k) + (b * b * b - b) * m_.row(k + 1)) * (h * h) / 6.0)
                      .transpose();
            break;
        case 1:
            out = slopeAt(k, x - x_[k]);
            break;
        case 2:
            out = (a * m_.row(k) + b * m_.row(k + 1)).transpose();
            break;
        default:
            fail("NaturalCubicSpline::evaluate: order must be 0, 1 or 2, got ", order);
    }
}

}  // namespace neuromech
