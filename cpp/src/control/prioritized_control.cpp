// Prioritized multi-task control (Sentis & Khatib 2005) on the L^T D L factors of M.
#include "neuromech/control/prioritized_control.hpp"

#include <algorithm>

#include "neuromech/control/operational_space.hpp"
#include "neuromech/core/error.hpp"

namespace neuromech {

TaskPriorityRecursion::TaskPriorityRecursion(int n, const std::vector<int>& dims)
    : gamma_(Eigen::VectorXd::Zero(n)), N_(Eigen::MatrixXd::Identity(n, n)) {
    for (int m : dims) {
        if (m < 1) fail("TaskPriorityRecursion: a task has dimension ", m);
        jp_.emplace_back(Eigen::MatrixXd::Zero(m, n));
        wjpt_.emplace_back(Eigen::MatrixXd::Zero(n, m));
        jbar_.emplace_back(Eigen::MatrixXd::Zero(n, m));
        lambda_.emplace_back(Eigen::MatrixXd::Zero(m, m));
        lambdaInv_.emplace_back(Eigen::MatrixXd::Zero(m, m));
        force_.emplace_back(Eigen::VectorXd::Zero(m));
        err_.emplace_back(Eigen::VectorXd::Zero(m));
        rank_.push_back(0);
        inverse_.emplace_back(m);
    }
}

void TaskPriorityRecursion::reset() {
    gamma_.setZero();
    N_.setIdentity();
}

void TaskPriorityRecursion::addTask(int t, const Eigen::Ref<const Eigen::MatrixXd>& J,
                                    const Eigen::Ref<const Eigen::MatrixXd>& X,
                                    const Eigen::Ref<const Eigen::VectorXd>& c,
                                    const Eigen::Ref<const Eigen::VectorXd>& xdd,
                                    const PsdInverseOptions& options) {
    // With N W = W N^T (W-weighted projectors): W J_p^T = N X, J_p W J_p^T = J N X, and the
    // acceleration the higher tasks' Gamma gives task t is J W Gamma = X^T Gamma.
    Eigen::MatrixXd& wjpt = wjpt_[t];
    wjpt.noalias() = N_ * X;
    jp_[t].noalias() = J * N_;
    lambdaInv_[t].noalias() = J * wjpt;
    // Rank decided against the unprojected J W J^T: a task fully inside the higher tasks' span
    // has a projected inertia of pure rounding.
    double scale = 0.0;
    for (int i = 0; i < J.rows(); ++i) scale = std::max(scale, J.row(i).dot(X.col(i)));
    rank_[t] = inverse_[t].compute(lambdaInv_[t], lambda_[t], options, scale);
    Eigen::VectorXd& e = err_[t];
    e = xdd - c;
    e.noalias() -= X.transpose() * gamma_;
    force_[t].noalias() = lambda_[t] * e;
    gamma_.noalias() += jp_[t].transpose() * force_[t];
    jbar_[t].noalias() = wjpt * lambda_[t];
    N_.noalias() -= jbar_[t] * jp_[t];
}

void checkPriorityOrder(const std::vector<int>& order, int k) {
    if (static_cast<int>(order.size()) != k)
        fail("priority order has ", order.size(), " entries; expected one per task (", k, ")");
    for (int t = 0; t < k; ++t)
        if (std::count(order.begin(), order.end(), t) != 1)
            fail("priority order must list every task index 0..", k - 1, " once; task ", t,
                 " appears ", std::count(order.begin(), order.end(), t), " times");
}

PrioritizedControl::PrioritizedControl(const Model& model, const std::vector<int>& taskDims,
                                       const PsdInverseOptions& options)
    : nu_(model.nu()),
      dims_(taskDims),
      options_(options),
      rec_(model.nu(), taskDims),
      y_(Eigen::VectorXd::Zero(model.nu())),
      qdd_(Eigen::VectorXd::Zero(model.nu())) {
    if (taskDims.empty()) fail("PrioritizedControl: no tasks");
    for (size_t t = 0; t < taskDims.size(); ++t) {
        order_.push_back(static_cast<int>(t));
        X_.emplace_back(Eigen::MatrixXd::Zero(nu_, taskDims[t]));
        c_.emplace_back(Eigen::VectorXd::Zero(taskDims[t]));
    }
}

void PrioritizedControl::setPriorityOrder(const std::vector<int>& order) {
    checkPriorityOrder(order, static_cast<int>(dims_.size()));
    std::copy(order.begin(), order.end(), order_.begin());
}

void PrioritizedControl::compute(const Model& model, Data& data, const std::vector<Task*>& tasks,
                                 const std::vector<Eigen::VectorXd>& xdd) {
    const int k = static_cast<int>(dims_.size());
    if (static_cast<int>(tasks.size()) != k || static_cast<int>(xdd.size()) != k)
        fail("PrioritizedControl: ", tasks.size(), " tasks and ", xdd.size(),
             " accelerations given; expected ", k);
    for (int t = 0; t < k; ++t) {
        if (!tasks[t] || tasks[t]->dim() != dims_[t] || tasks[t]->nu() != nu_)
            fail("PrioritizedControl: task ", t, " must have dimension ", dims_[t], " on ", nu_,
                 " speeds");
        checkSize("desired task acceleration", xdd[t].size(), dims_[t]);
    }
    computeControlDynamics(model, data);
    // y = M^-1 (b + g): the free acceleration is -y; c_t = Jdot u - J y.
    y_ = data.bias + data.gravity;
    solveMassMatrixColumns(model, data, y_);
    for (int t = 0; t < k; ++t) {
        Task& task = *tasks[t];
        task.update(model, data);
        X_[t] = task.jacobian().transpose();
        solveMassMatrixColumns(model, data, X_[t]);
        c_[t] = task.jdotU();
        c_[t].noalias() -= task.jacobian() * y_;
    }
    rec_.reset();
    for (int t : order_) rec_.addTask(t, tasks[t]->jacobian(), X_[t], c_[t], xdd[t], options_);
    qdd_ = rec_.gamma();
    solveMassMatrixColumns(model, data, qdd_);
    qdd_ -= y_;
}

}  // namespace neuromech
