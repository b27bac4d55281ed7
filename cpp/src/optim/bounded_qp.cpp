#include "neuromech/optim/bounded_qp.hpp"

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

BoundedQP::BoundedQP(int m, int n) : m_(m), n_(n), S_(m, m), ldlt_(m), state_(n, 0) {
    if (m < 0 || n <= 0) fail("BoundedQP: need m >= 0 and n > 0, got m = ", m, ", n = ", n);
    lambda_.setZero(m);
    mu_.setZero(n);
    rhs_.setZero(m);
    xnew_.setZero(std::max(n, m));
    winv_.setZero(n);
    g_.setZero(n);
}

BoundedQPResult BoundedQP::solve(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::VectorXd>& b,
                                 const Eigen::Ref<const Eigen::VectorXd>& w,
                                 const Eigen::Ref<const Eigen::VectorXd>& lo,
                                 const Eigen::Ref<const Eigen::VectorXd>& hi, Eigen::Ref<Eigen::VectorXd> x,
                                 int maxIterations) {
    if (A.rows() != m_ || A.cols() != n_)
        fail("BoundedQP: A has shape (", A.rows(), ", ", A.cols(), "); expected (", m_, ", ", n_, ")");
    checkSize("b", b.size(), m_);
    checkSize("w", w.size(), n_);
    checkSize("lo", lo.size(), n_);
    checkSize("hi", hi.size(), n_);
    checkSize("x", x.size(), n_);
    for (int i = 0; i < n_; ++i) {
        if (!(w[i] > 0) || !std::isfinite(w[i])) fail("BoundedQP: weight ", i, " is ", w[i], "; expected > 0");
        if (!(lo[i] <= hi[i])) fail("BoundedQP: bounds of variable ", i, " are [", lo[i], ", ", hi[i], "]");
        winv_[i] = 1.0 / w[i];
    }
    if (!b.allFinite()) fail("BoundedQP: b is not finite");
    if (!lambda_.allFinite()) lambda_.setZero();
    // The primal minimizer for given multipliers: x_i = clip((A^T lambda)_i / w_i, lo_i, hi_i).
    auto primal = [&](const Eigen::VectorXd& lam, Eigen::Ref<Eigen::VectorXd> xo) {
        g_.noalias() = A.transpose() * lam;
        double phi = 0.0;
        for (int i = 0; i < n_; ++i) {
            const double u = g_[i] * winv_[i];
            xo[i] = std::clamp(u, lo[i], hi[i]);
            state_[i] = u <= lo[i] ? -1 : (u >= hi[i] ? 1 : 0);
            phi += 0.5 * w[i] * xo[i] * xo[i] - g_[i] * xo[i];
        }
        return phi + b.dot(lam);  // the concave dual function
    };
    BoundedQPResult res;
    const double tol = 1e-10 * (1.0 + b.cwiseAbs().maxCoeff());
    double dual = primal(lambda_, x);
    for (res.iterations = 0; res.iterations < maxIterations; ++res.iterations) {
        rhs_.noalias() = b - A * x;  // dual gradient
        if (rhs_.cwiseAbs().maxCoeff() <= tol) break;
        // Semismooth Newton step on the dual: (A_F W_F^-1 A_F^T) d = b - A x.
        S_.setZero();  // lower triangle only: LDLT reads the lower triangle
        for (int i = 0; i < n_; ++i)
            if (state_[i] == 0) S_.selfadjointView<Eigen::Lower>().rankUpdate(A.col(i), winv_[i]);
        const double ridge = 1e-12 * (1.0 + S_.diagonal().cwiseAbs().maxCoeff());
        for (int k = 0; k < m_; ++k) S_(k, k) += ridge;
        ldlt_.compute(S_);
        xnew_.head(m_) = ldlt_.solve(rhs_);
        // Backtracking (Armijo) on the dual function.
        const double slope = rhs_.dot(xnew_.head(m_));
        double t = 1.0, trial = 0.0;
        bool moved = false;
        for (int k = 0; k < 60; ++k, t *= 0.5) {
            trial = primal(lambda_ + t * xnew_.head(m_), x);
            if (trial >= dual + 1e-4 * t * slope) {
                moved = true;
                break;
            }
        }
        if (!moved) {
            primal(lambda_, x);
            break;
        }
        lambda_ += t * xnew_.head(m_);
        dual = trial;
    }
    primal(lambda_, x);
    // Bound multipliers: positive = upper bound active, negative = lower bound active.
    for (int i = 0; i < n_; ++i) mu_[i] = state_[i] == 0 ? 0.0 : g_[i] - w[i] * x[i];
    res.cost = 0.5 * (w.array() * x.array().square()).sum();
    rhs_.noalias() = A * x - b;
    res.equalityResidual = rhs_.cwiseAbs().maxCoeff();
    if (res.equalityResidual > 1e-8 * (1.0 + b.cwiseAbs().maxCoeff())) {
        res.status = res.iterations >= maxIterations ? BoundedQPResult::Status::IterationLimit
                                                     : BoundedQPResult::Status::Infeasible;
        // Rows that the bounds cannot meet: the largest residual first.
        std::vector<std::pair<double, int>> rows;
        for (int k = 0; k < m_; ++k)
            if (std::abs(rhs_[k]) > 1e-8 * (1.0 + std::abs(b[k]))) rows.emplace_back(-std::abs(rhs_[k]), k);
        std::sort(rows.begin(), rows.end());
        for (auto& r : rows) res.unmetRows.push_back(r.second);
        // An infeasible problem drives the multipliers without bound: restart cold next time.
        lambda_.setZero();
    }
    return res;
}

}  // namespace neuromech
