#pragma once
/// @file pid.hpp
/// A discrete vector PID law, as the task controllers of the balance controller (Mansouri et al.
/// 2017, IEEE TNSRE 25(10): one gain set for every task):
///   a = kp e + ki I + kd (rdot - xdot),   e = r - x,   I_{k+1} = clamp(I_k + e dt, +-limit),
/// with xdot the measured rate and rdot the reference rate supplied analytically by the caller
/// (r is never differentiated numerically, so a step in r gives no derivative kick). On a
/// double-integrator plant xdd = a (what operational-space control makes of each task) with a
/// still reference, the continuous closed loop is s^3 + kd s^2 + kp s + ki = 0.
#include <Eigen/Core>
#include <limits>

namespace neuromech {

/// One gain set, the same for every coordinate of a PID.
struct PidGains {
    double kp = 0.0;  ///< proportional [1/s^2] (acceleration per unit error)
    double ki = 0.0;  ///< integral [1/s^3]
    double kd = 0.0;  ///< derivative [1/s]
    /// Anti-windup bound on each component of the integral of the error [unit s], > 0.
    double integralLimit = std::numeric_limits<double>::infinity();
};

/// Throws std::invalid_argument unless the gains are finite and >= 0 and integralLimit > 0.
void checkPidGains(const PidGains& g);

/// Vector PID with a fixed sample period; allocation-free step.
class Pid {
  public:
    /// For signals of `size` (> 0) sampled every `dt` [s] (> 0); throws std::invalid_argument.
    Pid(int size, double dt, const PidGains& gains);
    /// Output a [size] for reference r, its rate rdot, measurement x and measured rate xdot;
    /// then integrates the error over one period (forward Euler: the output uses the integral
    /// before this step).
    const Eigen::VectorXd& step(const Eigen::Ref<const Eigen::VectorXd>& r,
                                const Eigen::Ref<const Eigen::VectorXd>& rdot,
                                const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::VectorXd>& xdot);
    /// Integral back to zero.
    void reset();
    const PidGains& gains() const { return gains_; }
    double dt() const { return dt_; }
    int size() const { return static_cast<int>(out_.size()); }
    /// Integral of the error [size].
    const Eigen::VectorXd& integral() const { return integral_; }
    /// The last output [size].
    const Eigen::VectorXd& output() const { return out_; }

  private:
    double dt_;
    PidGains gains_;
    Eigen::VectorXd integral_, out_;
};

}  // namespace neuromech
