#include "neuromech/optim/bounded_qp.hpp"

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {
// Farkas certificate of {A x = b, lo <= x <= hi} = empty: a y with
// b.y > max over the box of (A^T y).x = sum_i max(g_i lo_i, g_i hi_i), g = A^T y (then no x in the
// box meets A x = b; Farkas 1902). A component |g_i| <= 1e-11 colMax_i |y|_1 counts as 0: the
// verdict then holds for A perturbed by at most 1e-11 of each column's largest entry, which
// keeps rounding noise in A (e.g. a zero moment arm computed as 1e-17) times an infinite bound
// from hiding a certificate. Relative margin 1e-9 against rounding in c.
bool certifiesInfeasibility(const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::VectorXd& y,
                            const Eigen::VectorXd& g, const Eigen::Ref<const Eigen::VectorXd>& lo,
                            const Eigen::Ref<const Eigen::VectorXd>& hi,
                            const Eigen::VectorXd& colMax) {
    double c = 0.0, scale = 0.0, y1 = 0.0;
    for (int k = 0; k < b.size(); ++k) {
        c += b[k] * y[k];
        scale += std::abs(b[k] * y[k]);
        y1 += std::abs(y[k]);
    }
    for (int i = 0; i < g.size(); ++i) {
        if (std::abs(g[i]) <= 1e-11 * colMax[i] * y1) continue;
        if (g[i] > 0) {
            c -= g[i] * hi[i];
            scale += g[i] * std::abs(hi[i]);
        } else {
            c -= g[i] * lo[i];
            scale -= g[i] * std::abs(lo[i]);
        }
    }
    return std::isfinite(c) && c > 1e-9 * scale;
}
}  // namespace

BoundedQP::BoundedQP(int m, int n)
    : m_(m), n_(n), S_(m, m), K_(m, m), llt_(m), ldlt_(m), state_(n, 0), assembled_(n, 0) {
    if (m < 0 || n <= 0) fail("BoundedQP: need m >= 0 and n > 0, got m = ", m, ", n = ", n);
    lambda_.setZero(m);
    mu_.setZero(n);
    rhs_.setZero(m);
    d_.setZero(m);
    y_.setZero(m);
    winv_.setZero(n);
    g_.setZero(n);
    gd_.setZero(n);
    gt_.setZero(n);
    colMax_.setZero(n);
    B_.setZero(m, n);
    rows_.reserve(m);
}

double BoundedQP::primalFromG(const Eigen::VectorXd& g, const Eigen::Ref<const Eigen::VectorXd>& w,
                              const Eigen::Ref<const Eigen::VectorXd>& lo,
                              const Eigen::Ref<const Eigen::VectorXd>& hi,
                              Eigen::Ref<Eigen::VectorXd> x) {
    // x_i = clip((A^T lambda)_i / w_i, lo_i, hi_i); returns min_x 1/2 x'Wx - g.x over the box.
    // Branch-free (the states flip unpredictably): min/max and comparisons as 0/1.
    double phi = 0.0;
    for (int i = 0; i < n_; ++i) {
        const double u = g[i] * winv_[i];
        const double xi = std::min(std::max(u, lo[i]), hi[i]);
        const int atLo = u <= lo[i], atHi = u >= hi[i];
        x[i] = xi;
        state_[i] = atHi * (1 - atLo) - atLo;
        phi += 0.5 * w[i] * xi * xi - g[i] * xi;
    }
    return phi;
}

BoundedQP::Ascent BoundedQP::ascend(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::VectorXd>& b,
                                    const Eigen::Ref<const Eigen::VectorXd>& w,
                                    const Eigen::Ref<const Eigen::VectorXd>& lo,
                                    const Eigen::Ref<const Eigen::VectorXd>& hi,
                                    Eigen::Ref<Eigen::VectorXd> x, int maxIterations, double eps,
                                    int& iterations) {
    // Maximizes the concave dual phi(lambda) - eps/2 |lambda|^2 (eps = 0: the QP itself; eps > 0:
    // the elastic problem, see solve()). g_ = A^T lambda is kept current.
    const double tol = 1e-10 * (1.0 + b.cwiseAbs().maxCoeff());
    g_.noalias() = A.transpose() * lambda_;
    double lam2 = lambda_.squaredNorm();
    double dual = primalFromG(g_, w, lo, hi, x) + b.dot(lambda_) - 0.5 * eps * lam2;
    for (iterations = 0; iterations < maxIterations; ++iterations) {
        rhs_.noalias() = b - A * x;  // dual gradient
        if (eps > 0) rhs_ -= eps * lambda_;
        if (rhs_.cwiseAbs().maxCoeff() <= tol) return Ascent::Converged;
        // Semismooth Newton step on the dual: (A_F W_F^-1 A_F^T + eps I) d = gradient.
        // S = sum over the free set of a_i a_i^T / w_i, lower triangle only (what LLT/LDLT read):
        // built once per call as B B^T (B the free columns scaled by W^-1/2, one blocked
        // symmetric product, no heap), then kept current by a rank-1 update for each variable
        // that entered (+) or left (-) the free set since, while those are fewer than half the
        // free set (the active set settles within a few iterations of a warm start).
        int nf = 0, changed = 0;
        for (int i = 0; i < n_; ++i) {
            nf += state_[i] == 0;
            changed += (state_[i] == 0) != (assembled_[i] == 0);
        }
        if (iterations == 0 || 2 * changed > nf) {
            nf = 0;
            for (int i = 0; i < n_; ++i)
                if (state_[i] == 0) B_.col(nf++) = std::sqrt(winv_[i]) * A.col(i);
            S_.setZero();
            if (nf > 0) S_.selfadjointView<Eigen::Lower>().rankUpdate(B_.leftCols(nf));
        } else {
            for (int i = 0; i < n_; ++i)
                if ((state_[i] == 0) != (assembled_[i] == 0))
                    S_.selfadjointView<Eigen::Lower>().rankUpdate(
                        A.col(i), state_[i] == 0 ? winv_[i] : -winv_[i]);
        }
        assembled_ = state_;
        const double ridge = 1e-12 * (1.0 + S_.diagonal().cwiseAbs().maxCoeff());
        K_ = S_;
        for (int k = 0; k < m_; ++k) K_(k, k) += ridge + eps;
        // Cholesky (K is positive definite by the ridge); the pivoted LDLT if rounding defeats it.
        llt_.compute(K_);
        if (llt_.info() == Eigen::Success) {
            d_ = llt_.solve(rhs_);
        } else {
            ldlt_.compute(K_);
            d_ = ldlt_.solve(rhs_);
        }
        gd_.noalias() = A.transpose() * d_;
        // An infeasible problem has an unbounded dual: the Newton direction (or the multipliers
        // themselves) soon becomes a Farkas certificate. O(n + m) per iteration given g_, gd_.
        if (eps == 0 && (certifiesInfeasibility(b, d_, gd_, lo, hi, colMax_) ||
                         certifiesInfeasibility(b, lambda_, g_, lo, hi, colMax_)))
            return Ascent::Certified;
        // Past the usual warm-started solve (2 iterations): also the dominant part of d (the rows
        // the ridge sends to infinity when no variable can serve them), one more A^T product.
        if (eps == 0 && iterations >= 2) {
            const double big = 1e-6 * d_.cwiseAbs().maxCoeff();
            int kept = 0;
            for (int k = 0; k < m_; ++k) {
                y_[k] = std::abs(d_[k]) >= big ? d_[k] : 0.0;
                kept += y_[k] != 0.0;
            }
            if (kept < m_) {
                gt_.noalias() = A.transpose() * y_;
                if (certifiesInfeasibility(b, y_, gt_, lo, hi, colMax_)) return Ascent::Certified;
            }
        }
        // Backtracking (Armijo) on the dual function along lambda + t d (A^T of it = g_ + t gd_).
        const double slope = rhs_.dot(d_), bd = b.dot(d_), ld = lambda_.dot(d_),
                     dd = d_.squaredNorm();
        const double bl = b.dot(lambda_);
        double t = 1.0, trial = 0.0;
        bool moved = false;
        for (int k = 0; k < 60; ++k, t *= 0.5) {
            gt_ = g_ + t * gd_;
            trial = primalFromG(gt_, w, lo, hi, x) + bl + t * bd -
                    0.5 * eps * (lam2 + 2 * t * ld + t * t * dd);
            if (trial >= dual + 1e-4 * t * slope) {
                moved = true;
                break;
            }
        }
        if (!moved) {
            primalFromG(g_, w, lo, hi, x);
            return Ascent::Stalled;
        }
        lambda_ += t * d_;
        g_.swap(gt_);
        lam2 = lambda_.squaredNorm();
        dual = trial;
    }
    return Ascent::IterationLimit;
}

BoundedQPResult BoundedQP::solve(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                 const Eigen::Ref<const Eigen::VectorXd>& b,
                                 const Eigen::Ref<const Eigen::VectorXd>& w,
                                 const Eigen::Ref<const Eigen::VectorXd>& lo,
                                 const Eigen::Ref<const Eigen::VectorXd>& hi,
                                 Eigen::Ref<Eigen::VectorXd> x, int maxIterations) {
    if (A.rows() != m_ || A.cols() != n_)
        fail("BoundedQP: A has shape (", A.rows(), ", ", A.cols(), "); expected (", m_, ", ", n_,
             ")");
    checkSize("b", b.size(), m_);
    checkSize("w", w.size(), n_);
    checkSize("lo", lo.size(), n_);
    checkSize("hi", hi.size(), n_);
    checkSize("x", x.size(), n_);
    for (int i = 0; i < n_; ++i) {
        if (!(w[i] > 0) || !std::isfinite(w[i]))
            fail("BoundedQP: weight ", i, " is ", w[i], "; expected > 0");
        if (!(lo[i] <= hi[i]))
            fail("BoundedQP: bounds of variable ", i, " are [", lo[i], ", ", hi[i], "]");
        winv_[i] = 1.0 / w[i];
        colMax_[i] = m_ > 0 ? A.col(i).cwiseAbs().maxCoeff() : 0.0;
    }
    if (!b.allFinite()) fail("BoundedQP: b is not finite");
    if (!lambda_.allFinite()) lambda_.setZero();
    BoundedQPResult res;
    const Ascent outcome = ascend(A, b, w, lo, hi, x, maxIterations, 0.0, res.iterations);
    g_.noalias() = A.transpose() * lambda_;
    primalFromG(g_, w, lo, hi, x);
    // Product first: "A x - b" in one expression makes a heap temporary.
    rhs_.noalias() = A * x;
    rhs_ -= b;
    res.equalityResidual = rhs_.cwiseAbs().maxCoeff();
    if (outcome == Ascent::Certified ||
        res.equalityResidual > 1e-8 * (1.0 + b.cwiseAbs().maxCoeff())) {
        // Phase 1 (rare path): the elastic problem min 1/2 x'Wx + 1/(2 eps) |A x - b|^2 over the
        // box, whose dual is the QP's plus -eps/2 |lambda|^2 (strongly concave, so it converges).
        // Its x is the nearest to feasible (bounded least squares, the cheapest such x as eps ->
        // 0), and its lambda = (b - A x) / eps is a Farkas certificate when the problem is
        // infeasible.
        double diag = 0.0;
        for (int k = 0; k < m_; ++k)
            diag = std::max(diag, (A.row(k).array().square() * winv_.array().transpose()).sum());
        // Continuation in eps from 1e-2 to 1e-10 of the largest diagonal of A W^-1 A^T, each
        // stage warm started from the last: first in two stages (usually about 10 iterations
        // in all), and if a stage needs more than 30, in five stages with lambda scaled like
        // (b - A x) / eps (slower, but robust).
        const double epsEnd = 1e-10 * (1.0 + diag);
        auto phase1 = [&](double factor, bool scaleLambda, int cap) {
            lambda_.setZero();
            for (double eps = 1e-2 * (1.0 + diag);; eps *= factor) {
                int it = 0;
                const Ascent a = ascend(A, b, w, lo, hi, x, cap, eps, it);
                res.phase1Iterations += it;
                if (a != Ascent::Converged && cap < maxIterations) return false;
                if (eps <= epsEnd * 1.5) return true;
                if (scaleLambda) lambda_ /= factor;
            }
        };
        if (!phase1(1e-8, false, 30)) phase1(1e-2, true, maxIterations);
        g_.noalias() = A.transpose() * lambda_;
        primalFromG(g_, w, lo, hi, x);
        const bool proven =
            outcome == Ascent::Certified || certifiesInfeasibility(b, lambda_, g_, lo, hi, colMax_);
        res.status = proven || outcome == Ascent::Stalled ? BoundedQPResult::Status::Infeasible
                                                          : BoundedQPResult::Status::IterationLimit;
        rhs_.noalias() = A * x;
        rhs_ -= b;
        res.equalityResidual = rhs_.cwiseAbs().maxCoeff();
        // Rows that the bounds cannot meet: the largest residual first.
        rows_.clear();  // reserved for m rows: no allocation here
        for (int k = 0; k < m_; ++k)
            if (std::abs(rhs_[k]) > 1e-8 * (1.0 + std::abs(b[k])))
                rows_.emplace_back(-std::abs(rhs_[k]), k);
        std::sort(rows_.begin(), rows_.end());
        for (auto& r : rows_) res.unmetRows.push_back(r.second);
    }
    // Bound multipliers: positive = upper bound active, negative = lower bound active.
    for (int i = 0; i < n_; ++i) mu_[i] = state_[i] == 0 ? 0.0 : g_[i] - w[i] * x[i];
    res.cost = 0.5 * (w.array() * x.array().square()).sum();
    // An infeasible problem drives the multipliers without bound: restart cold next time.
    if (res.status != BoundedQPResult::Status::Optimal) lambda_.setZero();
    return res;
}

}  // namespace neuromech
