#pragma once
/// @file bounded_qp.hpp
/// The static-optimization quadratic programme: minimize 1/2 sum_i w_i x_i^2 subject to
/// A x = b and lo <= x <= hi, with w > 0 (diagonal weights). Solved exactly by a primal active-set
/// dual active-set (semismooth Newton) method: x(lambda) = clip(W^-1 A^T lambda, lo, hi), and
/// each step solves the small dual system (A_F W_F^-1 A_F^T) d = b - A x over the free set F
/// (size = rows of A), with a backtracking line search on the concave dual function (Nocedal &
/// Wright 2006, ch. 16; Qi & Sun 1993). Warm started from the previous multipliers; no allocation
/// on the feasible path. Infeasibility (no x in the box meets A x = b) is detected within a few
/// iterations by a Farkas certificate y (b.y > max over the box of y.A x; Farkas 1902), tested at
/// O(n + m) per iteration on the Newton direction and the multipliers; a phase 1 then solves the
/// elastic problem min 1/2 x'Wx + |A x - b|^2 / (2 eps) (bounded least squares as eps -> 0, by
/// continuation in eps) for the reported x.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace neuromech {

/// Outcome of a solve.
struct BoundedQPResult {
    enum class Status { Optimal, Infeasible, IterationLimit };
    Status status = Status::Optimal;
    int iterations = 0;        ///< dual Newton iterations to the verdict (optimal or certificate)
    int phase1Iterations = 0;  ///< when not Optimal: iterations of the nearest-point solve
    double cost = 0.0;         ///< 1/2 sum w x^2
    double equalityResidual = 0.0;  ///< max |A x - b|
    /// Rows of A that cannot be met within the bounds (Infeasible): the largest |A x - b| first,
    /// with x the nearest-to-feasible point of the box (bounded least squares).
    std::vector<int> unmetRows;
};

/// Workspace for problems of fixed size (m equality rows, n variables).
class BoundedQP {
  public:
    BoundedQP(int m, int n);
    /// Solves; x is the solution on exit (the warm start is the multipliers of the last solve).
    /// Status: Optimal; Infeasible (proven by a Farkas certificate, or the dual ascent stalled);
    /// IterationLimit (maxIterations reached without a certificate). When not Optimal, x is the
    /// box point nearest to meeting A x = b and the next solve starts cold.
    /// lambda [m]: equality multipliers (A^T lambda = W x on the free set). Never allocates when
    /// Optimal (unmetRows is filled otherwise).
    BoundedQPResult solve(const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::VectorXd>& b,
                          const Eigen::Ref<const Eigen::VectorXd>& w,
                          const Eigen::Ref<const Eigen::VectorXd>& lo,
                          const Eigen::Ref<const Eigen::VectorXd>& hi,
                          Eigen::Ref<Eigen::VectorXd> x, int maxIterations = 500);
    /// Multipliers of the last solve: equality [m] (W x = A^T lambda on the free set) and bound [n]
    /// ((A^T lambda - W x)_i: positive = upper bound active, negative = lower bound active, 0 =
    /// free).
    const Eigen::VectorXd& lambda() const { return lambda_; }
    const Eigen::VectorXd& boundMultipliers() const { return mu_; }
    /// A^T lambda of the last solve [n] (x = clip(W^-1 A^T lambda)); after a solve that is not
    /// Optimal, of the multipliers before lambda() was reset to 0.
    const Eigen::VectorXd& dualProduct() const { return g_; }

  private:
    enum class Ascent { Converged, Certified, Stalled, IterationLimit };
    // Dual ascent from lambda_ on phi(lambda) - eps/2 |lambda|^2; x = primal point on exit.
    Ascent ascend(const Eigen::Ref<const Eigen::MatrixXd>& A,
                  const Eigen::Ref<const Eigen::VectorXd>& b,
                  const Eigen::Ref<const Eigen::VectorXd>& w,
                  const Eigen::Ref<const Eigen::VectorXd>& lo,
                  const Eigen::Ref<const Eigen::VectorXd>& hi, Eigen::Ref<Eigen::VectorXd> x,
                  int maxIterations, double eps, int& iterations);
    // x = clip(W^-1 g, lo, hi) and the free/bound state; returns min over the box of 1/2 x'Wx -
    // g.x.
    double primalFromG(const Eigen::VectorXd& g, const Eigen::Ref<const Eigen::VectorXd>& w,
                       const Eigen::Ref<const Eigen::VectorXd>& lo,
                       const Eigen::Ref<const Eigen::VectorXd>& hi, Eigen::Ref<Eigen::VectorXd> x);
    int m_, n_;
    Eigen::MatrixXd S_;  // A_F W_F^-1 A_F^T (lower triangle), kept across iterations
    Eigen::MatrixXd K_;  // S_ + (ridge + eps) I, factored
    Eigen::MatrixXd B_;  // A_F W_F^-1/2, gathered free columns [m x n]
    Eigen::LLT<Eigen::MatrixXd> llt_;
    Eigen::LDLT<Eigen::MatrixXd> ldlt_;  // fallback when llt_ fails
    Eigen::VectorXd lambda_, mu_, rhs_, d_, winv_, g_, gd_, gt_, colMax_,
        y_;                                     // g_ = A^T lambda_, gd_ = A^T d_
    std::vector<int> state_;                    // -1 at lower bound, +1 at upper, 0 free
    std::vector<int> assembled_;                // state_ when S_ was last brought up to date
    std::vector<std::pair<double, int>> rows_;  // unmet rows by residual (reserved m)
};

}  // namespace neuromech
