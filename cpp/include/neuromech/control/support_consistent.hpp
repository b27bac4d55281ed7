#pragma once
/// @file support_consistent.hpp
/// Support-consistent prioritized whole-body control of a floating-base model standing on contact
/// points (Sentis 2007, "Synthesis and control of whole-body behaviors in humanoid systems", PhD
/// thesis, Stanford; Sentis, Park & Khatib 2010, "Compliant control of multicontact and
/// center-of-mass behaviors in humanoid robots", IEEE Trans. Robot. 26(3)).
///
/// With the contact points' Jacobian Js [ns x nu] (3 rows per point in contact), Lambda_s =
/// (Js M^-1 Js^T)^+, Jsbar = M^-1 Js^T Lambda_s, Ns = I - Jsbar Js, and the actuation selection U
/// [na x nu] (the pelvis' 6 DoF unactuated), the constrained dynamics are
///   M qdd + Ns^T (b + g) + Js^T Lambda_s Jsdot u = (U Ns)^T Gamma,   Js qdd + Jsdot u = 0,
/// with contact forces Fs = Lambda_s (Js M^-1 (b + g - U^T Gamma) - Jsdot u) on the points (M qdd +
/// b + g = U^T Gamma + Js^T Fs). A task xdd = J qdd + Jdot u has the support-consistent Jacobian
/// J* = J (U Ns)bar = Psi Phi*^+ [m x na] with Phi* = U Ns M^-1 Ns^T U^T and Psi = J M^-1 Ns^T U^T,
/// and inertia Lambda* = (J* Phi* J*^T)^+. Tasks are composed by the priority recursion of
/// prioritized_control.hpp in the actuated space with W = Phi*, so that the torques act on the
/// actuated DoF only, keep the contacts still and let lower tasks never disturb higher ones.
/// Several points on one body make Js rank-deficient (Lambda_s is then a pseudo-inverse, and the
/// contact forces the minimum-norm set); Js qdd + Jsdot u = 0 holds exactly when the points are at
/// rest (Js u = 0), as on the ground (otherwise in the least-squares sense).
#include <Eigen/Core>
#include <vector>

#include "neuromech/control/prioritized_control.hpp"
#include "neuromech/control/psd_inverse.hpp"
#include "neuromech/control/task.hpp"

namespace neuromech {

/// A point fixed on a body that can be held still by a contact (e.g. heel, metatarsal heads).
struct ContactPoint {
    int body = 0;                                       ///< Model body index (>= 1)
    Eigen::Vector3d station = Eigen::Vector3d::Zero();  ///< in the body frame [m]
};

/// The u indices of the joints that attach bodies to ground (a floating base: gait2392's pelvis
/// gives 0..5): the DoF a support-consistent controller leaves unactuated by default.
std::vector<int> floatingBaseDofs(const Model& model);

/// Support-consistent prioritized control; buffers sized at construction (allocation-free step).
class SupportConsistentControl {
  public:
    /// For `contacts` (all in contact initially), tasks of dimensions `taskDims`, and the u
    /// indices `unactuated` that receive no actuation. Throws std::out_of_range / invalid_argument
    /// on a bad body or index.
    SupportConsistentControl(const Model& model, std::vector<ContactPoint> contacts,
                             const std::vector<int>& taskDims, const std::vector<int>& unactuated,
                             const PsdInverseOptions& options = {});
    /// Which contact points are in contact (one flag per point). Allocation-free.
    void setContactActive(const std::vector<bool>& active);
    /// Sets the priority order: order[0] is the highest-priority task index. Allocation-free.
    void setPriorityOrder(const std::vector<int>& order);
    const std::vector<int>& priorityOrder() const { return order_; }
    /// Damping D [1/s] >= 0 of the support's rotation about each ground axis (x, y, z), a
    /// stabilization of the velocity constraint after Baumgarte 1972: with w the support
    /// points' angular velocity (least squares over their velocities relative to their mean,
    /// v_i - vbar = w x d_i, d_i = r_i - rbar) each point's constraint becomes J_i qdd + Jdot_i u
    /// = alpha x d_i, alpha = -D .* w, so that a support that rotates, e.g. a foot rocking on
    /// compliant contacts about its long axis (ground x), is braked toward rest instead of being
    /// held at its angular velocity, while a translating platform that carries it is not
    /// resisted; zero (default): Js qdd + Jsdot u = 0. With fewer than three non-collinear
    /// points in contact the rotation about their line is not seen and stays undamped. Throws
    /// std::invalid_argument for a negative or non-finite component.
    void setSupportDamping(const Eigen::Vector3d& damping);
    const Eigen::Vector3d& supportDamping() const { return damping_; }

    /// One control step at the state in data (setState done): M, factors, b, g, contact
    /// Jacobian, Ns, Phi*, the tasks' updates and support-consistent Jacobians, the priority
    /// recursion, then torques, contact forces and accelerations. Allocation-free.
    void compute(const Model& model, Data& data, const std::vector<Task*>& tasks,
                 const std::vector<Eigen::VectorXd>& xdd);

    /// Generalized forces U^T Gamma [nu] (zero on the unactuated DoF).
    const Eigen::VectorXd& torque() const { return tau_; }
    /// Actuated torques Gamma [na], in the order of actuated().
    const Eigen::VectorXd& actuatedTorque() const { return rec_.gamma(); }
    /// Contact forces on the points [N, ground], 3 per point (zero for points not in contact).
    const Eigen::VectorXd& contactForces() const { return forces_; }
    /// Generalized accelerations of the constrained system [nu].
    const Eigen::VectorXd& accelerations() const { return qdd_; }
    /// The actuated u indices (rows of U).
    const std::vector<int>& actuated() const { return act_; }
    /// Number of rows of Js (3 per point in contact).
    int numContactRows() const { return ns_; }
    /// Js [numContactRows() x nu] (top rows of the buffer), Lambda_s, Ns [nu x nu].
    Eigen::Ref<const Eigen::MatrixXd> contactJacobian() const { return Js_.topRows(ns_); }
    Eigen::Ref<const Eigen::MatrixXd> contactLambda() const { return Ls_.topLeftCorner(ns_, ns_); }
    const Eigen::MatrixXd& contactNullspace() const { return Ns_; }
    /// Rank of Js M^-1 Js^T (6 per foot with three or more non-collinear points).
    int contactRank() const { return contactRank_; }
    /// Phi* = U Ns M^-1 Ns^T U^T [na x na] and its pseudo-inverse; rank of Phi*.
    const Eigen::MatrixXd& phi() const { return phi_; }
    const Eigen::MatrixXd& phiInverse() const { return phiInv_; }
    int phiRank() const { return phiRank_; }
    /// Support-consistent Jacobian J*_t [m_t x na] of task t.
    const Eigen::MatrixXd& supportJacobian(int t) const { return jstar_[t]; }
    /// The recursion of the last step in the actuated space: per task, J*_{t|prec},
    /// Lambda*_{t|prec} (for the highest task, Lambda*_t), forces and ranks.
    const TaskPriorityRecursion& recursion() const { return rec_; }

  private:
    int nu_, na_, ns_ = 0, contactRank_ = 0, phiRank_ = 0;
    Eigen::Vector3d damping_ = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> dpos_;
    std::vector<ContactPoint> contacts_;
    std::vector<bool> active_;
    std::vector<int> act_, dims_, order_;
    PsdInverseOptions options_;
    PsdInverse contactInverse_, phiInverseWs_;
    TaskPriorityRecursion rec_;
    Eigen::MatrixXd Js_, Ls_, LsInv_, XsL_, Ns_, UXs_, UXsL_, phi_, phiInv_, JsX_;
    Eigen::VectorXd jsdu_, vs_, fs0_, qdd0_, qdd_, tau_, forces_, fsAll_, rs_, UXsG_;
    // All right-hand sides of M^-1, solved at once (row-major: contiguous rows): columns
    // [b + g | Js^T (3 per point) | U^T | J_0^T | J_1^T | ...].
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> B_;
    int offS_ = 1, offA_ = 0;
    std::vector<int> offT_;
    std::vector<Eigen::MatrixXd> psiT_, jstar_;
    std::vector<Eigen::VectorXd> c_;
};

}  // namespace neuromech
