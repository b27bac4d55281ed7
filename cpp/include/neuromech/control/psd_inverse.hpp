#pragma once
/// @file psd_inverse.hpp
/// Inverse, Moore-Penrose pseudo-inverse or damped inverse of a symmetric positive semi-definite
/// matrix by Cholesky factorization with diagonal pivoting (rank-revealing; Higham 2002,
/// "Accuracy and Stability of Numerical Algorithms", sec. 10.3), allocation-free up to a maximum
/// size. Used for the task-space inertias Lambda = (J M^-1 J^T)^-1 of the controllers.
#include <Eigen/Core>

namespace neuromech {

/// How PsdInverse treats a singular matrix.
struct PsdInverseOptions {
    /// A pivot below relativeTolerance * max(largest diagonal entry, the `scale` passed to
    /// compute) counts as zero (rank deficiency).
    double relativeTolerance = 1e-10;
    /// 0: a rank-deficient matrix gets its Moore-Penrose pseudo-inverse; > 0: it gets the damped
    /// inverse (A + damping^2 I)^-1 instead. A full-rank matrix always gets its exact inverse.
    double damping = 0.0;
};

/// Workspace for the inverse of symmetric PSD matrices of size up to maxDim.
class PsdInverse {
  public:
    /// An empty workspace (for containers); use the sized constructor.
    PsdInverse() = default;
    /// Buffers for matrices up to maxDim x maxDim.
    explicit PsdInverse(int maxDim);

    /// out = A^-1, A^+ or (A + damping^2 I)^-1 (see PsdInverseOptions) for a symmetric PSD
    /// matrix A (only its lower triangle is read); `out` must have A's size. Returns the numerical
    /// rank of A. `scale` (>= 0) is a reference magnitude of A's diagonal for the rank decision
    /// (e.g. the unprojected task inertia when A is a projected one, which may be all rounding).
    /// Throws std::invalid_argument if A is larger than maxDim or not square.
    int compute(const Eigen::Ref<const Eigen::MatrixXd>& A, Eigen::Ref<Eigen::MatrixXd> out,
                const PsdInverseOptions& options = {}, double scale = 0.0);

    /// Largest size handled.
    int maxDim() const { return static_cast<int>(W_.rows()); }

  private:
    // Pivoted Cholesky of W (n x n) in place: P A P^T = L L^T, L in W's first `rank` columns.
    int factor(int n, double relTol, double scale);
    Eigen::MatrixXd W_, G_, E_;
    Eigen::VectorXi perm_;
};

}  // namespace neuromech
