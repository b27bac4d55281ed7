#pragma once
/// @file smoothing_spline.hpp
/// Woltring's (1986) generalized cross-validatory spline (GCVSPL) of odd degree through samples,
/// via Simbody's SplineFitter: with error variance 0 it interpolates (what OpenSim's
/// InverseDynamicsTool uses, degree 5, to differentiate coordinates twice). Several columns share
/// the abscissa.
#include <Eigen/Core>
#include <memory>
#include <vector>

namespace neuromech {

/// A set of splines y_j(x), j = 0..m-1.
class SmoothingSpline {
  public:
    /// degree: 1, 3, 5 or 7; x: [n] strictly increasing; y: [n x m]; errorVariance >= 0
    /// (0 = interpolating), or < 0 to choose the smoothing by generalized cross validation.
    SmoothingSpline(int degree, const Eigen::VectorXd& x, const Eigen::MatrixXd& y,
                    double errorVariance = 0.0);
    ~SmoothingSpline();
    SmoothingSpline(SmoothingSpline&&) noexcept;
    /// Values (order 0) or derivatives (order 1..degree) of all columns at x into out [m].
    void evaluate(double x, int order, Eigen::Ref<Eigen::VectorXd> out) const;
    int numColumns() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace neuromech
