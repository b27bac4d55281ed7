#pragma once
/// @file static_optimization_allocation.hpp
/// The muscle stage of the balance controller (Mansouri et al. 2017, IEEE TNSRE 25(10)): at
/// each control step, static optimization (Crowninshield & Brand 1981; the one-frame solver of
/// static_optimization_trial.hpp, min sum a^2 + reserves^2, A x = tau) turns the controller's
/// desired generalized forces into muscle activations in [0, 1] and reserve torques, and the
/// muscles' rigid-tendon forces times their moment arms (plus reserves) replace the joint
/// torques. When the simulation is muscle-driven (ControllerOutput::excitations sized for the
/// muscles there) the activations are written into the excitations and out.tau carries the
/// reserve torques only (the muscles make their own forces); a torque-driven simulation applies
/// the muscles' and reserves' generalized forces A x. Allocation-free per step.
///
/// With passive muscles (the muscle-driven loop with rigid tendons): the forces the muscles
/// make at activation 0 (clamped by the model to its minimum activation a_min: passive elastic
/// and damping force plus a_min's active force) at the current lengths and speeds are
/// subtracted from the desired torque before the optimization, tau_active = tau - R^T F_0, so
/// that the activations above a_min make the desired torque together with them, as in the
/// physiological static optimization of Anderson & Pandy 2001 (OpenSim's StaticOptimization
/// ignores passive forces); the excitations are then a_min + a, a in [0, 1 - a_min], and a
/// torque-driven loop applies A x + R^T F_0. With setForwardForces the muscles' forces are the
/// forward muscles' own, linearized at the last step's activations (their tangent), not
/// OpenSim's force at full activation per unit activation: Thelen 2003's force-velocity relation
/// scales the maximum shortening velocity by 0.25 + 0.75 a, so a moving muscle's force is not
/// linear in activation (measured on gait2392 at speeds up to 1.5 rad/s: 8 N m of generalized
/// force missed without it, 2e-9 N m with it at the fixed point of repeated steps).
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "neuromech/control/balance_controller.hpp"
#include "neuromech/muscle/geometry_path.hpp"
#include "neuromech/muscle/inextensible_tendon_force.hpp"
#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/optim/static_optimization_trial.hpp"

namespace neuromech {

/// Static optimization from desired torques to muscle activations and the torques they make.
class StaticOptimizationAllocation : public TorqueAllocation {
  public:
    /// paths: the model's PathSet; pathRows[j]: its row of muscle j; maxIsometricForce
    /// [muscles] [N]; physiology: force per unit activation (none: the maximum isometric force);
    /// reserveCoordinates: u indices with a reserve CoordinateActuator of optimal force
    /// reserveOptimalForce [N m] (unbounded control); passiveMuscles: the forward model's
    /// muscles (one per allocated muscle, in allocation order; rigid tendons, fiber state
    /// ignored) whose forces at activation 0 are counted as known (file comment); the
    /// activation bounds are then [0, 1 - a_min]. Throws std::invalid_argument on sizes.
    StaticOptimizationAllocation(ModelPtr model, PathSet paths, std::vector<int> pathRows,
                                 Eigen::VectorXd maxIsometricForce,
                                 std::optional<InextensibleTendonForce> physiology,
                                 std::vector<int> reserveCoordinates,
                                 double reserveOptimalForce = 1.0,
                                 std::optional<MuscleSet> passiveMuscles = std::nullopt);
    int numExcitations() const override { return nm_; }
    /// Checks that the simulated model has this allocation's model's nq and nu (throws
    /// std::invalid_argument) and resets the activation estimate (setActivationLead) to the
    /// muscles' default activations.
    void initialize(const Model& model) override;
    /// With passive muscles in a muscle-driven loop with activation dynamics: excitations that
    /// make the activations approach the optimal ones a* at the rate (a* - a) / T, with
    /// T = `lead` [s] (computed muscle control's excitation law, Thelen et al. 2003, J Biomech
    /// 36:321: e solves da/dt(e, a) = (a* - a) / T, bisection on [a_min, 1]). The activation a
    /// is the allocation's own estimate: its excitations, held between ticks, integrated
    /// through the muscles' activation dynamics (RK4, 4 steps per tick) from each muscle's
    /// default_activation at the first tick. 0 (default): the excitations are a*. Throws
    /// std::invalid_argument for lead < 0 or without passive muscles.
    void setActivationLead(double lead);
    /// The activations the estimate starts from at the first tick (the simulation's initial
    /// activations) [muscles], each clamped to [a_min, 1]; empty: every muscle's
    /// default_activation. Throws std::invalid_argument on size.
    void setInitialActivations(const Eigen::VectorXd& activations);
    /// With passive muscles: each step's muscle forces are the forward muscles' own, linearized
    /// at the last step's activations (StaticOptimizationTrial::linearizeAt; the first step's:
    /// the initial ones), so that a muscle-driven plant makes the optimized forces although its
    /// force-velocity relation depends on activation (Thelen 2003), instead of OpenSim's force
    /// at full activation (default: off). Throws std::invalid_argument without passive
    /// muscles.
    void setForwardForces(bool on);
    bool forwardForces() const { return forwardOn_; }
    /// The activation estimate [muscles] (setActivationLead).
    const Eigen::VectorXd& activationEstimate() const { return aEst_; }
    /// The muscles' generalized force at activation 0, R^T F_0, of the last step [nu] (zero
    /// without passive muscles; with setForwardForces the linearization's force at a_min)
    /// [N m or N].
    const Eigen::VectorXd& passiveTorque() const { return trial_->knownTorque(); }
    /// One step at in's state: the muscle paths and the torques' frame of the model this
    /// allocation was built for (in.data when in.model is that model; else its own kinematics
    /// at (*in.q, *in.u)). Allocation-free.
    void allocate(const ControllerInput& in, const Eigen::VectorXd& tauDesired,
                  ControllerOutput& out) override;

    /// Of the last step: activations [muscles], reserve torques [reserves] [N m], the report.
    Eigen::Ref<const Eigen::VectorXd> activations() const { return x_.head(nm_); }
    Eigen::Ref<const Eigen::VectorXd> reserveTorques() const { return force_.tail(nr_); }
    const SOFrameReport& lastReport() const { return report_; }
    /// Since construction: steps, steps whose QP was not optimal, max |reserve torque| [N m],
    /// max |A x - tau| [N m].
    long steps() const { return steps_; }
    long failures() const { return failures_; }
    double maxReserve() const { return maxReserve_; }
    double maxResidual() const { return maxResidual_; }
    /// The time [s] of the first step whose QP was not optimal (NaN if none) and its status.
    double firstFailureTime() const { return firstFailureTime_; }
    BoundedQPResult::Status firstFailureStatus() const { return firstFailureStatus_; }

  private:
    ModelPtr model_;
    // Kinematics of model_ when the input is of another model.
    std::unique_ptr<Data> ownData_;
    PathSet paths_;
    std::unique_ptr<StaticOptimizationTrial> trial_;
    std::optional<MuscleSet> passive_;
    Eigen::VectorXd minActivation_;
    double lead_ = 0.0, tPrev_ = 0.0;
    bool started_ = false, forwardOn_ = false;
    // Absolute activations of the last step (setForwardForces).
    Eigen::VectorXd aLast_;
    Eigen::VectorXd aEst_, ePrev_, aInitial_;
    void propagateActivations(double dt);
    double leadExcitation(int j, double target) const;
    int nm_, nr_;
    Eigen::VectorXd x_, force_;
    SOFrameReport report_;
    long steps_ = 0, failures_ = 0;
    double maxReserve_ = 0, maxResidual_ = 0;
    double firstFailureTime_ = std::numeric_limits<double>::quiet_NaN();
    BoundedQPResult::Status firstFailureStatus_ = BoundedQPResult::Status::Optimal;
};

}  // namespace neuromech
