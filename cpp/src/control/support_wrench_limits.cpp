// Unilateral friction limits on a support-consistent solution: the contact-force QP of
// whole-body control (Wensing & Orin 2013; Koolen et al. 2016) on the points' friction pyramids
// (contact wrench cone of a surface: Caron, Pham & Nakamura 2015).
#include "neuromech/control/support_wrench_limits.hpp"

#include <cmath>
#include <limits>

#include "neuromech/core/error.hpp"

namespace neuromech {

SupportWrenchLimits::SupportWrenchLimits(const Model& model, int numPoints, int numTasks,
                                         const std::vector<int>& unactuated,
                                         SupportWrenchLimitSettings settings)
    : nu_(model.nu()),
      np_(numPoints),
      nt_(numTasks),
      s_(std::move(settings)),
      unact_(unactuated),
      qp_(static_cast<int>(unactuated.size()), model.nu() + 4 * numPoints) {
    if (np_ < 1) fail("SupportWrenchLimits: needs at least one support point, got ", np_);
    if (unact_.empty()) fail("SupportWrenchLimits: no unactuated DoF given");
    for (int i : unact_)
        if (i < 0 || i >= nu_)
            failIndex("SupportWrenchLimits: unactuated index ", i, " is outside [0, ", nu_, ")");
    if (!(s_.friction > 0) || !std::isfinite(s_.friction))
        fail("SupportWrenchLimits: friction must be finite and > 0, got ", s_.friction);
    if (!(s_.minLoad >= 0) || !std::isfinite(s_.minLoad))
        fail("SupportWrenchLimits: minLoad must be finite and >= 0 N, got ", s_.minLoad);
    if (static_cast<int>(s_.taskWeights.size()) != nt_)
        fail("SupportWrenchLimits: ", s_.taskWeights.size(), " task weights for ", nt_, " tasks");
    for (double w : s_.taskWeights)
        if (!(w >= 0) || !std::isfinite(w))
            fail("SupportWrenchLimits: task weights must be finite and >= 0, got ", w);
    if (!(s_.inertiaWeight > 0) || !(s_.forceWeight > 0))
        fail("SupportWrenchLimits: inertiaWeight and forceWeight must be > 0, got ",
             s_.inertiaWeight, " and ", s_.forceWeight);
    // Pyramid edges n +- mu t (ground y up): F_x = mu (b0 - b1), F_y = sum b, F_z = mu (b2 - b3).
    const double mu = s_.friction;
    edges_ << mu, -mu, 0, 0, 1, 1, 1, 1, 0, 0, mu, -mu;
    const int nb = static_cast<int>(unact_.size()), n = nu_ + 4 * np_;
    H_ = NsH_ = Qz_ = Eigen::MatrixXd::Zero(nu_, nu_);
    P_ = Eigen::MatrixXd::Zero(nu_, nb);
    A_ = Eigen::MatrixXd::Zero(nb, n);
    JsU_ = Eigen::MatrixXd::Zero(nb, 3 * np_);
    llt_ = Eigen::LLT<Eigen::MatrixXd>(nu_);
    b_ = Eigen::VectorXd::Zero(nb);
    w_ = Eigen::VectorXd::Ones(n);
    w_.tail(4 * np_).setConstant(s_.forceWeight);
    lo_ = Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity());
    hi_ = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
    lo_.tail(4 * np_).setConstant(s_.minLoad / 4.0);
    x_ = Eigen::VectorXd::Zero(n);
    z_ = dqdd_ = mdq_ = tau_ = qdd_ = Eigen::VectorXd::Zero(nu_);
    df_ = forces_ = Eigen::VectorXd::Zero(3 * np_);
}

void SupportWrenchLimits::setTaskWeight(int task, double weight) {
    if (task < 0 || task >= nt_)
        failIndex("SupportWrenchLimits: task ", task, " is outside [0, ", nt_, ")");
    if (!(weight >= 0) || !std::isfinite(weight))
        fail("SupportWrenchLimits: task weights must be finite and >= 0, got ", weight);
    s_.taskWeights[task] = weight;
}

bool SupportWrenchLimits::withinLimits(const Eigen::Ref<const Eigen::VectorXd>& f,
                                       double tol) const {
    checkSize("SupportWrenchLimits forces", f.size(), 3 * np_);
    for (int k = 0; k < np_; ++k) {
        const double fx = f[3 * k], fy = f[3 * k + 1], fz = f[3 * k + 2];
        if (fy < s_.minLoad - tol) return false;
        if (std::abs(fx) + std::abs(fz) > s_.friction * fy + tol) return false;
    }
    return true;
}

void SupportWrenchLimits::compute(const Model& model, const Data& data,
                                  const SupportConsistentControl& osc,
                                  const std::vector<Task*>& tasks) {
    if (osc.numContactRows() != 3 * np_)
        fail("SupportWrenchLimits: the controller holds ", osc.numContactRows() / 3,
             " support points; expected all ", np_);
    if (static_cast<int>(tasks.size()) != nt_)
        fail("SupportWrenchLimits: ", tasks.size(), " tasks given; expected ", nt_);
    const Eigen::VectorXd& f0 = osc.contactForces();
    tau_ = osc.torque();
    qdd_ = osc.accelerations();
    forces_ = f0;
    limited_ = false;
    taskCost_ = 0.0;
    if (withinLimits(f0, 1e-9 * std::max(1.0, f0.cwiseAbs().maxCoeff()))) return;
    limited_ = true;
    const Eigen::MatrixXd& M = data.M;
    const Eigen::MatrixXd& Ns = osc.contactNullspace();
    const auto Js = osc.contactJacobian();
    const int nb = static_cast<int>(unact_.size());

    // Cost on z (dqdd = Ns z): Ns^T (sum_t w_t J_t^T J_t + eps M) Ns + delta I = L L^T.
    H_ = s_.inertiaWeight * M;
    for (int t = 0; t < nt_; ++t)
        if (s_.taskWeights[t] > 0)
            H_.noalias() +=
                s_.taskWeights[t] * tasks[t]->jacobian().transpose() * tasks[t]->jacobian();
    NsH_.noalias() = Ns.transpose() * H_;
    Qz_.noalias() = NsH_ * Ns;
    const double delta = 1e-10 * std::max(1.0, Qz_.diagonal().maxCoeff());
    Qz_.diagonal().array() += delta;
    llt_.compute(Qz_);
    if (llt_.info() != Eigen::Success)
        fail("SupportWrenchLimits: the cost matrix is not positive definite");

    // Unactuated rows: (M_u Ns) L^-T y - Js_u^T G beta = -Js_u^T F*.
    for (int r = 0; r < nb; ++r) {
        P_.col(r).noalias() = Ns.transpose() * M.row(unact_[r]).transpose();
        JsU_.row(r) = Js.col(unact_[r]).transpose();
    }
    for (int r = 0; r < nb; ++r) llt_.matrixL().solveInPlace(P_.col(r));
    A_.leftCols(nu_) = P_.transpose();
    for (int k = 0; k < np_; ++k) {
        A_.middleCols(nu_ + 4 * k, 4).noalias() = JsU_.middleCols(3 * k, 3) * edges_;
        A_.middleCols(nu_ + 4 * k, 4) *= -1.0;
    }
    b_.noalias() = -JsU_ * f0;
    result_ = qp_.solve(A_, b_, w_, lo_, hi_, x_);
    // Without an optimum (not expected: dqdd is free, so the wrench rows can always be met) keep
    // the controller's solution rather than torques that leave the pelvis actuated.
    if (result_.status != BoundedQPResult::Status::Optimal) {
        limited_ = false;
        return;
    }

    // Back to accelerations, forces and torques.
    z_ = x_.head(nu_);
    llt_.matrixU().solveInPlace(z_);
    dqdd_.noalias() = Ns * z_;
    for (int k = 0; k < np_; ++k)
        forces_.segment<3>(3 * k).noalias() = edges_ * x_.segment<4>(nu_ + 4 * k);
    df_ = forces_ - f0;
    mdq_.noalias() = M * dqdd_;
    tau_ += mdq_;
    tau_.noalias() -= Js.transpose() * df_;
    // The unactuated rows are the programme's equality constraints: zero to its residual.
    for (int i : unact_) tau_[i] = 0.0;
    qdd_ += dqdd_;
    // sum_t w_t |J_t dqdd|^2 = dqdd' (H - eps M) dqdd.
    z_.noalias() = H_ * dqdd_;
    taskCost_ = dqdd_.dot(z_) - s_.inertiaWeight * dqdd_.dot(mdq_);
}

}  // namespace neuromech
