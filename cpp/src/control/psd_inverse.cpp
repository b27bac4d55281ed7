// Inverse / pseudo-inverse of a symmetric PSD matrix by pivoted Cholesky (Higham 2002, sec. 10.3).
// With P A P^T = L L^T, L [n x r] of full column rank, A = B B^T for B = P^T L and the
// Moore-Penrose pseudo-inverse is A^+ = B (B^T B)^-2 B^T = (B C)(B C)^T with C = (L^T L)^-1.
#include "neuromech/control/psd_inverse.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "neuromech/core/error.hpp"

namespace neuromech {

PsdInverse::PsdInverse(int maxDim)
    : W_(Eigen::MatrixXd::Zero(maxDim, maxDim)),
      G_(Eigen::MatrixXd::Zero(maxDim, maxDim)),
      E_(Eigen::MatrixXd::Zero(maxDim, maxDim)),
      perm_(Eigen::VectorXi::Zero(maxDim)) {}

int PsdInverse::factor(int n, double relTol, double scale) {
    Eigen::MatrixXd& W = W_;
    double maxDiag = 0.0;
    for (int i = 0; i < n; ++i) maxDiag = std::max(maxDiag, W(i, i));
    const double tol = relTol * std::max(maxDiag, scale);
    for (int i = 0; i < n; ++i) perm_[i] = i;
    for (int k = 0; k < n; ++k) {
        int p = k;
        for (int i = k + 1; i < n; ++i)
            if (W(i, i) > W(p, p)) p = i;
        if (!(W(p, p) > tol) || maxDiag <= 0.0) return k;
        if (p != k) {
            // Symmetric swap of rows/columns k and p on the lower triangle (full copy kept).
            W.row(k).head(n).swap(W.row(p).head(n));
            W.col(k).head(n).swap(W.col(p).head(n));
            std::swap(perm_[k], perm_[p]);
        }
        const double lkk = std::sqrt(W(k, k));
        W(k, k) = lkk;
        for (int i = k + 1; i < n; ++i) W(i, k) /= lkk;
        for (int j = k + 1; j < n; ++j)
            for (int i = j; i < n; ++i) {
                W(i, j) -= W(i, k) * W(j, k);
                W(j, i) = W(i, j);
            }
    }
    return n;
}

int PsdInverse::compute(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Ref<Eigen::MatrixXd> out,
                        const PsdInverseOptions& options, double scale) {
    const int n = static_cast<int>(A.rows());
    if (A.cols() != n) fail("PsdInverse: matrix is ", A.rows(), " x ", A.cols(), ", not square");
    if (n > maxDim())
        fail("PsdInverse: matrix of size ", n, " exceeds the workspace size ", maxDim());
    if (out.rows() != n || out.cols() != n)
        fail("PsdInverse: output is ", out.rows(), " x ", out.cols(), "; expected ", n, " x ", n);
    if (n == 0) return 0;
    // Symmetric copy from the lower triangle.
    for (int j = 0; j < n; ++j)
        for (int i = j; i < n; ++i) W_(i, j) = W_(j, i) = A(i, j);
    int rank = factor(n, options.relativeTolerance, scale);
    if (rank < n && options.damping > 0.0) {
        const double d2 = options.damping * options.damping;
        for (int j = 0; j < n; ++j)
            for (int i = j; i < n; ++i) W_(i, j) = W_(j, i) = A(i, j) + (i == j ? d2 : 0.0);
        const int r2 = factor(n, 0.0, 0.0);
        if (r2 < n) fail("PsdInverse: matrix is not positive semi-definite");
    }
    const int r = (rank < n && options.damping > 0.0) ? n : rank;
    auto L = W_.topLeftCorner(n, r);
    auto E = E_.topLeftCorner(n, r);
    if (r == n) {
        // E = L^-T (n x n, upper triangular): solve L^T E = I column by column; A^-1 = E E^T.
        E.setIdentity();
        for (int c = 0; c < n; ++c)
            for (int i = n - 1; i >= 0; --i) {
                double s = E(i, c);
                for (int k = i + 1; k < n; ++k) s -= W_(k, i) * E(k, c);
                E(i, c) = s / W_(i, i);
            }
    } else if (r > 0) {
        // G = L^T L (r x r) = U^T U by Cholesky; E = L G^-1 = L U^-1 U^-T.
        auto G = G_.topLeftCorner(r, r);
        for (int j = 0; j < r; ++j)
            for (int i = j; i < r; ++i) {
                double s = 0.0;
                for (int k = i; k < n; ++k) s += L(k, i) * L(k, j);  // L(k, i) = 0 for k < i
                G(i, j) = G(j, i) = s;
            }
        // In-place Cholesky of G (lower factor R with G = R R^T).
        for (int k = 0; k < r; ++k) {
            double d = G(k, k);
            for (int m = 0; m < k; ++m) d -= G(k, m) * G(k, m);
            if (!(d > 0)) fail("PsdInverse: rank-revealing factor is not of full column rank");
            const double rkk = std::sqrt(d);
            G(k, k) = rkk;
            for (int i = k + 1; i < r; ++i) {
                double s = G(i, k);
                for (int m = 0; m < k; ++m) s -= G(i, m) * G(k, m);
                G(i, k) = s / rkk;
            }
        }
        // E = L G^-1 = L R^-T R^-1: rows e of L solve e R R^T = l, i.e. R R^T e^T = l^T.
        for (int row = 0; row < n; ++row) {
            for (int c = 0; c < r; ++c) E(row, c) = row >= c ? L(row, c) : 0.0;  // lower trapezoid
            // forward: R y = l^T
            for (int i = 0; i < r; ++i) {
                double s = E(row, i);
                for (int m = 0; m < i; ++m) s -= G(i, m) * E(row, m);
                E(row, i) = s / G(i, i);
            }
            // backward: R^T e^T = y
            for (int i = r - 1; i >= 0; --i) {
                double s = E(row, i);
                for (int m = i + 1; m < r; ++m) s -= G(m, i) * E(row, m);
                E(row, i) = s / G(i, i);
            }
        }
    }
    // out = P^T E E^T P: out(perm[i], perm[j]) = (E E^T)(i, j).
    for (int j = 0; j < n; ++j)
        for (int i = j; i < n; ++i) {
            const double s = r > 0 ? E.row(i).dot(E.row(j)) : 0.0;
            out(perm_[i], perm_[j]) = s;
            out(perm_[j], perm_[i]) = s;
        }
    return rank;
}

}  // namespace neuromech
