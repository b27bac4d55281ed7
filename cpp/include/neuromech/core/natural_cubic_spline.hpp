#pragma once
/// @file natural_cubic_spline.hpp
/// Interpolating natural cubic spline (second derivative zero at both ends) through samples
/// (x_i, y_i): what OpenSim's GCVSpline of degree 3 with zero error variance reduces to
/// (Woltring 1986). Used to sample measured loads and kinematics between their time stamps.
#include <Eigen/Core>

namespace neuromech {

/// Several columns sharing one strictly increasing abscissa. Outside [x_0, x_n-1] the spline is
/// continued linearly with the end slope.
class NaturalCubicSpline {
  public:
    NaturalCubicSpline() = default;
    /// x: [n] strictly increasing (n >= 2); y: [n x m]. Throws std::invalid_argument otherwise.
    NaturalCubicSpline(const Eigen::VectorXd& x, const Eigen::MatrixXd& y);
    /// Values (order 0) or derivatives (order 1, 2) of all columns at x into out [m].
    void evaluate(double x, int order, Eigen::Ref<Eigen::VectorXd> out) const;
    int numColumns() const { return static_cast<int>(y_.cols()); }

  private:
    Eigen::VectorXd x_;
    Eigen::MatrixXd y_, m_;  // m_: second derivatives at the knots
};

}  // namespace neuromech
