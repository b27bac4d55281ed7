#pragma once
/// @file bounded_qp.hpp
/// The static-optimization quadratic programme: minimize 1/2 sum_i w_i x_i^2 subject to
/// A x = b and lo <= x <= hi, with w > 0 (diagonal weights). Solved exactly by a primal active-set
/// dual active-set (semismooth Newton) method: x(lambda) = clip(W^-1 A^T lambda, lo, hi), and
/// each step solves the small dual system (A_F W_F^-1 A_F^T) d = b - A x over the free set F
/// (size = rows of A), with a backtracking line search on the concave dual function (Nocedal &
/// Wright 2006, ch. 16; Qi & Sun 1993). Warm started from the previous multipliers; no allocation.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace neuromech {

/// Outcome of a solve.
struct BoundedQPResult {
    enum class Status { Optimal, Infeasible, IterationLimit };
    Status status = Status::Optimal;
    int iterations = 0;
    double cost = 0.0;               ///< 1/2 sum w x^2
    double equalityResidual = 0.0;   ///< max |A x - b|
    /// Rows of A that cannot be met within the bounds (Infeasible): the largest |A x - b| first.
    std::vector<int> unmetRows;
};

/// Workspace for problems of fixed size (m equality rows, n variables).
class BoundedQP {
public:
    BoundedQP(int m, int n);
    /// Solves; x is the solution on exit (the warm start is the multipliers of the last solve).
    /// lambda [m]: equality multipliers (A^T lambda = W x on the free set). Never allocates.
    BoundedQPResult solve(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                          const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Ref<const Eigen::VectorXd>& lo,
                          const Eigen::Ref<const Eigen::VectorXd>& hi, Eigen::Ref<Eigen::VectorXd> x,
                          int maxIterations = 500);
    /// Multipliers of the last solve: equality [m] (W x = A^T lambda on the free set) and bound [n]
    /// ((A^T lambda - W x)_i: positive = upper bound active, negative = lower bound active, 0 = free).
    const Eigen::VectorXd& lambda() const { return lambda_; }
    const Eigen::VectorXd& boundMultipliers() const { return mu_; }

private:
    int m_, n_;
    Eigen::MatrixXd S_;   // A_F W_F^-1 A_F^T
    Eigen::MatrixXd B_;   // A_F W_F^-1/2, gathered free columns [m x n]
    Eigen::LDLT<Eigen::MatrixXd> ldlt_;
    Eigen::VectorXd lambda_, mu_, rhs_, xnew_, winv_, g_;
    std::vector<int> state_;  // -1 at lower bound, +1 at upper, 0 free
};

}  // namespace neuromech
