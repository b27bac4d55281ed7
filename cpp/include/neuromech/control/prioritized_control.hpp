#pragma once
/// @file prioritized_control.hpp
/// Prioritized multi-task control (Sentis & Khatib 2005, "Synthesis of whole-body behaviors
/// through hierarchical control of behavioral primitives", Int. J. Humanoid Robot. 2(4)): the
/// torque Gamma = Gamma_1 + N_1^T (Gamma_2 + N_2^T (Gamma_3 + ...)), each lower task using its
/// Jacobian projected into the null space of all higher ones, J_{k|prec} = J_k N_prec(k), with
/// Lambda_{k|prec} = (J_{k|prec} W J_{k|prec}^T)^+ and N_prec(k+1) = N_prec(k) - Jbar_{k|prec}
/// J_{k|prec}. Lower tasks never disturb higher ones; a task that conflicts with higher ones is
/// tracked in the least-squares sense of its projected inverse inertia. Task order can be changed
/// at run time. Allocation-free per step.
#include <Eigen/Core>
#include <vector>

#include "neuromech/control/psd_inverse.hpp"
#include "neuromech/control/task.hpp"
#include "neuromech/multibody/data.hpp"

namespace neuromech {

/// The priority recursion in a generalized-force space of dimension n with a symmetric positive
/// semi-definite inverse inertia W (M^-1 for a free tree; the support-consistent Phi* in
/// support_consistent.hpp). Task t has Jacobian J_t [m_t x n] in that space, X_t = W J_t^T, and
/// acceleration xdd_t = J_t W Gamma + c_t. Buffers are per task (index t), sized at construction.
class TaskPriorityRecursion {
  public:
    /// Empty (for containers); use the sized constructor.
    TaskPriorityRecursion() = default;
    /// Buffers for tasks of dimensions `dims` in a space of dimension n.
    TaskPriorityRecursion(int n, const std::vector<int>& dims);
    /// Starts a step: Gamma = 0, N_prec = I.
    void reset();
    /// Adds task t below those added since reset(): solves for its force in the null space of
    /// the higher tasks and accumulates Gamma and N_prec. Allocation-free.
    void addTask(int t, const Eigen::Ref<const Eigen::MatrixXd>& J,
                 const Eigen::Ref<const Eigen::MatrixXd>& X,
                 const Eigen::Ref<const Eigen::VectorXd>& c,
                 const Eigen::Ref<const Eigen::VectorXd>& xdd, const PsdInverseOptions& options);

    int numTasks() const { return static_cast<int>(lambda_.size()); }
    /// The accumulated generalized force [n].
    const Eigen::VectorXd& gamma() const { return gamma_; }
    /// N_prec after the tasks added so far [n x n].
    const Eigen::MatrixXd& nullspace() const { return N_; }
    /// J_{t|prec} [m_t x n], Lambda_{t|prec} [m_t x m_t], its inverse, the task force F_{t|prec}
    /// [m_t], the numerical rank of Lambda_{t|prec}^-1 (m_t when the task is feasible).
    const Eigen::MatrixXd& projectedJacobian(int t) const { return jp_[t]; }
    const Eigen::MatrixXd& lambda(int t) const { return lambda_[t]; }
    const Eigen::MatrixXd& lambdaInv(int t) const { return lambdaInv_[t]; }
    const Eigen::VectorXd& force(int t) const { return force_[t]; }
    int rank(int t) const { return rank_[t]; }

  private:
    Eigen::VectorXd gamma_;
    Eigen::MatrixXd N_;
    std::vector<Eigen::MatrixXd> jp_, wjpt_, jbar_, lambda_, lambdaInv_;
    std::vector<Eigen::VectorXd> force_, err_;
    std::vector<int> rank_;
    std::vector<PsdInverse> inverse_;
};

/// Checks that `order` is a permutation of 0..k-1; throws std::invalid_argument otherwise.
void checkPriorityOrder(const std::vector<int>& order, int k);

/// Prioritized operational-space control of a tree with every DoF actuated (a fixed base, or a
/// floating base with the pelvis treated as actuated): M qdd + b + g = Gamma.
class PrioritizedControl {
  public:
    /// For tasks of dimensions `taskDims` (task t has dimension taskDims[t]) on `model`;
    /// priority order 0, 1, ... (task 0 highest).
    PrioritizedControl(const Model& model, const std::vector<int>& taskDims,
                       const PsdInverseOptions& options = {});
    /// Sets the priority order: order[0] is the highest-priority task index. Allocation-free.
    void setPriorityOrder(const std::vector<int>& order);
    const std::vector<int>& priorityOrder() const { return order_; }

    /// One control step at the state in data (setState done): computes M, its factors, b, g
    /// (computeControlDynamics), updates the tasks, and solves for the torque that tracks the
    /// desired task accelerations xdd[t] in priority order. tasks[t] must have dimension
    /// taskDims[t]. Allocation-free.
    void compute(const Model& model, Data& data, const std::vector<Task*>& tasks,
                 const std::vector<Eigen::VectorXd>& xdd);

    /// Generalized forces Gamma [nu] of the last step.
    const Eigen::VectorXd& torque() const { return rec_.gamma(); }
    /// Generalized accelerations M^-1 (Gamma - b - g) [nu] of the last step.
    const Eigen::VectorXd& accelerations() const { return qdd_; }
    /// The recursion of the last step (projected Jacobians, inertias, forces, ranks per task).
    const TaskPriorityRecursion& recursion() const { return rec_; }

  private:
    int nu_;
    std::vector<int> dims_, order_;
    PsdInverseOptions options_;
    TaskPriorityRecursion rec_;
    std::vector<Eigen::MatrixXd> X_;
    std::vector<Eigen::VectorXd> c_;
    Eigen::VectorXd y_, qdd_;
};

}  // namespace neuromech
