#pragma once
/// @file static_optimization_ipopt.hpp
/// Static optimization with a general activation exponent, solved by Ipopt (Waechter & Biegler
/// 2006, interior point with a filter line search): minimize sum_i w_i |x_i|^p subject to
/// A x = b and lo <= x <= hi (OpenSim's StaticOptimization objective with
/// activation_exponent = p; A = [R^T diag(f), G]). Exact gradient and constraint Jacobian (A is
/// linear); exact Hessian for p >= 2, limited-memory quasi-Newton below. The cross-check of the
/// dedicated quadratic solver (BoundedQP) and the solver for p != 2. Allocates (Ipopt does):
/// use BoundedQP in control loops.
// Waechter A, Biegler LT (2006) Math Program 106:25-57.
#include <Eigen/Core>
#include <memory>
#include <string>

namespace neuromech {

/// Outcome of one Ipopt solve.
struct IpoptSOResult {
    enum class Status { Optimal, Infeasible, Failed };
    Status status = Status::Failed;
    int ipoptStatus = 0;  ///< Ipopt's ApplicationReturnStatus
    int iterations = 0;
    double cost = 0.0;              ///< sum w |x|^p at the solution
    double equalityResidual = 0.0;  ///< max |A x - b|
    std::string message;            ///< Ipopt's status in words
};

/// Settings of the Ipopt solve.
struct IpoptSOSettings {
    double exponent = 2.0;               ///< p (>= 1)
    double tolerance = 1e-12;            ///< Ipopt tol (relative KKT error)
    double constraintTolerance = 1e-10;  ///< constr_viol_tol [units of b]
    int maxIterations = 1000;
};

/// min sum w |x|^p s.t. A x = b, lo <= x <= hi, for problems of m rows and n variables.
class StaticOptimizationIpopt {
  public:
    StaticOptimizationIpopt(int m, int n, IpoptSOSettings settings = {});
    ~StaticOptimizationIpopt();
    StaticOptimizationIpopt(const StaticOptimizationIpopt&) = delete;
    StaticOptimizationIpopt& operator=(const StaticOptimizationIpopt&) = delete;
    /// x: the starting point on entry (clipped into the bounds), the solution on exit.
    IpoptSOResult solve(const Eigen::Ref<const Eigen::MatrixXd>& A,
                        const Eigen::Ref<const Eigen::VectorXd>& b,
                        const Eigen::Ref<const Eigen::VectorXd>& w,
                        const Eigen::Ref<const Eigen::VectorXd>& lo,
                        const Eigen::Ref<const Eigen::VectorXd>& hi, Eigen::Ref<Eigen::VectorXd> x);
    const IpoptSOSettings& settings() const { return settings_; }

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    IpoptSOSettings settings_;
    int m_, n_;
};

}  // namespace neuromech
