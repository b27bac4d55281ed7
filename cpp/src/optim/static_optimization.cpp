#include "neuromech/optim/static_optimization.hpp"

#include "neuromech/core/error.hpp"

namespace neuromech {

StaticOptimizationSolver::StaticOptimizationSolver(int nu, int nm, int nr)
    : nu_(nu),
      nm_(nm),
      nr_(nr),
      qp_(nu, nm + nr),
      A_(nu, nm + nr),
      w_(Eigen::VectorXd::Ones(nm + nr)),
      r_(nu) {
    if (nu <= 0 || nm < 0 || nr < 0 || nm + nr == 0)
        fail("StaticOptimizationSolver: need nu > 0 and at least one actuator (nu = ", nu,
             ", nm = ", nm, ", nr = ", nr, ")");
}

StaticOptimizationResult StaticOptimizationSolver::solve(
    const Eigen::Ref<const Eigen::MatrixXd>& R, const Eigen::Ref<const Eigen::VectorXd>& fopt,
    const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& tau,
    const Eigen::Ref<const Eigen::VectorXd>& lo, const Eigen::Ref<const Eigen::VectorXd>& hi,
    Eigen::Ref<Eigen::VectorXd> x) {
    if (R.rows() != nm_ || R.cols() != nu_)
        fail("static optimization: R has shape (", R.rows(), ", ", R.cols(), "); expected (", nm_,
             ", ", nu_, ")");
    if (G.rows() != nu_ || G.cols() != nr_)
        fail("static optimization: G has shape (", G.rows(), ", ", G.cols(), "); expected (", nu_,
             ", ", nr_, ")");
    checkSize("fopt", fopt.size(), nm_);
    checkSize("tau", tau.size(), nu_);
    // A = [R^T diag(fopt), G].
    A_.leftCols(nm_).noalias() = R.transpose() * fopt.asDiagonal();
    A_.rightCols(nr_) = G;
    StaticOptimizationResult res;
    res.qp = qp_.solve(A_, tau, w_, lo, hi, x);
    r_.noalias() = A_ * x;  // (product first: "A x - b" in one expression makes a temporary)
    r_ -= tau;
    res.torqueResidual = r_.cwiseAbs().maxCoeff();
    return res;
}

}  // namespace neuromech
