#pragma once
/// @file static_optimization.hpp
/// One frame of static optimization (Crowninshield & Brand 1981; OpenSim's StaticOptimization
/// with exponent 2): minimize sum a_i^2 + sum c_k^2 over muscle activations a and reserve
/// controls c subject to R^T (a .* f_opt) + G c = tau and their bounds. Built on BoundedQP;
/// sized once, solve() allocates nothing (the balance controller calls it every control step).
#include <Eigen/Core>

#include "neuromech/optim/bounded_qp.hpp"

namespace neuromech {

/// Result of one frame.
struct StaticOptimizationResult {
    BoundedQPResult qp;
    double torqueResidual = 0.0;  ///< max |R^T F + G c - tau| [N m or N]
};

/// Workspace for nu generalized forces, nm muscles and nr reserve actuators.
class StaticOptimizationSolver {
  public:
    StaticOptimizationSolver(int nu, int nm, int nr);
    /// R: moment arms [nm x nu]; fopt: force per unit activation [nm] (N); G: reserve
    /// generalized forces per unit control [nu x nr]; tau: required generalized forces [nu];
    /// lo/hi: bounds of (a, c) [nm + nr]. x: (a, c) out [nm + nr].
    StaticOptimizationResult solve(const Eigen::Ref<const Eigen::MatrixXd>& R,
                                   const Eigen::Ref<const Eigen::VectorXd>& fopt,
                                   const Eigen::Ref<const Eigen::MatrixXd>& G,
                                   const Eigen::Ref<const Eigen::VectorXd>& tau,
                                   const Eigen::Ref<const Eigen::VectorXd>& lo,
                                   const Eigen::Ref<const Eigen::VectorXd>& hi,
                                   Eigen::Ref<Eigen::VectorXd> x);
    const BoundedQP& qp() const { return qp_; }

  private:
    int nu_, nm_, nr_;
    BoundedQP qp_;
    Eigen::MatrixXd A_;
    Eigen::VectorXd w_, r_;
};

}  // namespace neuromech
