#pragma once
/// @file support_wrench_limits.hpp
/// Unilateral, frictional limits on the support of a support-consistent controller.
///
/// SupportConsistentControl holds the support points still as if the foot were welded to the
/// ground, so its solution may ask the ground to pull (a negative normal force) or to give a
/// moment whose centre of pressure lies outside the foot. SupportWrenchLimits takes that solution
/// (accelerations qdd*, support forces F*, torques) and, when F* leaves the points' friction
/// pyramids, finds the smallest change of the accelerations, measured by the tasks' weighted
/// errors, for which the support can be carried by forces inside the pyramids: every point pushes
/// (normal force >= minLoad) and |F_x| + |F_z| <= friction F_y (the pyramid inscribed in the
/// Coulomb cone). The contact wrench cone of a surface contact is the sum of its points' cones
/// (Caron, Pham & Nakamura 2015, "Stability of surface contacts for humanoid robots", ICRA); the
/// quadratic programme is the contact-force QP of whole-body control (Wensing & Orin 2013,
/// "Generation of dynamic humanoid behaviors through task-space control with conic optimization",
/// ICRA; Koolen et al. 2016, Int. J. Humanoid Robot. 13(1)).
///
/// Unknowns: the acceleration change dqdd = Ns z (Ns the support null space of the controller,
/// so the points stay still) and the pyramid edge magnitudes beta >= 0 (4 per point, F = G beta).
/// Cost: sum_t w_t |J_t dqdd|^2 + eps |dqdd|^2_M + delta |z|^2 + rho |beta|^2; constraint: the
/// unactuated (pelvis) rows of the equations of motion, M_u dqdd = Js_u^T (G beta - F*), so that
/// the new torques tau* + M dqdd - Js^T (G beta - F*) stay zero there. With the Cholesky factor
/// L of the cost's z block, y = L^T z turns it into BoundedQP's diagonal form (6 equality rows,
/// nu + 4 p variables). Allocation-free after construction.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "neuromech/control/support_consistent.hpp"
#include "neuromech/control/task.hpp"
#include "neuromech/optim/bounded_qp.hpp"

namespace neuromech {

/// Parameters of SupportWrenchLimits (SI units).
struct SupportWrenchLimitSettings {
    /// Friction coefficient of the pyramid |F_x| + |F_z| <= friction F_y (ground y up). The
    /// pyramid is inscribed in the Coulomb cone of coefficient friction * sqrt(2) ... friction.
    double friction = 0.6;
    /// Least normal force of every support point [N] (> 0 keeps the centre of pressure that much
    /// inside the points' hull and every point loaded).
    double minLoad = 0.0;
    /// Weight of each task's squared acceleration error, per task index (as given to compute)
    /// [1/(task unit)^2]; the priority order of the controller is expressed by their ratios.
    std::vector<double> taskWeights;
    /// eps: weight of |dqdd|^2_M [1/(kg m^2)] (keeps the programme strictly convex).
    double inertiaWeight = 1e-6;
    /// rho: weight of |beta|^2 [1/N^2] (picks the least-force distribution among equals).
    double forceWeight = 1e-6;
};

/// Projects a SupportConsistentControl solution onto the unilateral friction limits of its
/// support points; buffers sized at construction.
class SupportWrenchLimits {
  public:
    /// For a controller with `numPoints` support points (all held) and `numTasks` tasks on
    /// `model`, the DoF `unactuated` (u indices) left without actuation. Throws
    /// std::invalid_argument on bad settings (friction <= 0, minLoad < 0, weights not one per
    /// task or negative).
    SupportWrenchLimits(const Model& model, int numPoints, int numTasks,
                        const std::vector<int>& unactuated, SupportWrenchLimitSettings settings);

    /// True if the support forces F [3 p, ground, y up] lie in the pyramids within `tol` [N].
    bool withinLimits(const Eigen::Ref<const Eigen::VectorXd>& forces, double tol = 1e-9) const;

    /// After osc.compute(model, data, tasks, ...) at the state in data: if its support forces
    /// leave the pyramids, solves the programme and stores the corrected torques, forces and
    /// accelerations (limited() true); otherwise, or if the programme has no optimum (result()
    /// says), copies the controller's (limited() false). data.M must be the mass matrix at the
    /// state (osc.compute leaves it). Every support point must be active in osc. Allocation-free
    /// on the optimal path.
    void compute(const Model& model, const Data& data, const SupportConsistentControl& osc,
                 const std::vector<Task*>& tasks);

    /// Generalized forces [nu] (zero on the unactuated DoF), support forces [3 p, N, ground] and
    /// accelerations [nu] of the last compute.
    const Eigen::VectorXd& torque() const { return tau_; }
    const Eigen::VectorXd& contactForces() const { return forces_; }
    const Eigen::VectorXd& accelerations() const { return qdd_; }
    /// Pyramid edge magnitudes beta [4 p, N] of the last limited compute (F_k = G beta_k; the
    /// edges of a point are n + mu x, n - mu x, n + mu z, n - mu z with n = ground y).
    Eigen::Ref<const Eigen::VectorXd> edgeForces() const { return x_.tail(4 * np_); }
    /// Whether the last compute changed the controller's solution.
    bool limited() const { return limited_; }
    /// Outcome of the last programme (meaningful when limited()).
    const BoundedQPResult& result() const { return result_; }
    /// Weighted task-error cost of the change, sum_t w_t |J_t dqdd|^2, of the last compute.
    double taskCost() const { return taskCost_; }
    const SupportWrenchLimitSettings& settings() const { return s_; }
    /// Sets the weight of task `task` (0 <= task < numTasks, weight finite and >= 0).
    void setTaskWeight(int task, double weight);

  private:
    int nu_, np_, nt_;
    SupportWrenchLimitSettings s_;
    std::vector<int> unact_;
    BoundedQP qp_;
    Eigen::Matrix<double, 3, 4> edges_;
    Eigen::MatrixXd H_, NsH_, Qz_, P_, A_, JsU_;
    Eigen::LLT<Eigen::MatrixXd> llt_;
    Eigen::VectorXd b_, w_, lo_, hi_, x_, z_, dqdd_, mdq_, df_, tau_, forces_, qdd_;
    BoundedQPResult result_;
    bool limited_ = false;
    double taskCost_ = 0.0;
};

}  // namespace neuromech
