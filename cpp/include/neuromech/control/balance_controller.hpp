#pragma once
/// @file balance_controller.hpp
/// The task-level balance controller of Mansouri et al. 2017 ("Development and validation of a
/// task-level balance controller for single-leg stance", IEEE TNSRE 25(10)): at every control
/// tick
///  (a) references: the whole-body CoM held at a fixed point (the standing position), the swing
///      foot and the torso at the positions that quadratic response surfaces (seed eq. 1,
///      python/neuromech/surrogate.py) predict from the CoM ground projection (X, Y) = (com_x,
///      com_z): y = b0 + b1 X + b2 Y + b3 X^2 + b4 XY + b5 Y^2;
///  (b) three PID task controllers (control/pid.hpp), one gain set for all tasks, give task
///      accelerations (derivative term on the error rate, with the reference rates analytic);
///  (c) those accelerations are delayed by the sensorimotor delay (60 ms) in a DelayLine;
///  (d) prioritized support-consistent operational-space control (support_consistent.hpp;
///      Sentis & Khatib 2005, Sentis 2007) turns them into joint torques with the support foot's
///      contact points held still and the floating base unactuated; priority CoM > swing foot >
///      torso by default, swappable; an optional joint-posture PD task below the three fills the
///      remaining null space (13 actuated DoF, 9 task coordinates on the 19-DoF model);
///  (e) optionally a TorqueAllocation stage (e.g. static optimization to muscle activations)
///      replaces the joint torques by what the muscles produce.
/// Everything in compute() is allocation-free.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "neuromech/control/com_task.hpp"
#include "neuromech/control/controller.hpp"
#include "neuromech/control/delay_line.hpp"
#include "neuromech/control/pid.hpp"
#include "neuromech/control/posture_task.hpp"
#include "neuromech/control/station_task.hpp"
#include "neuromech/control/support_consistent.hpp"
#include "neuromech/control/support_wrench_limits.hpp"

namespace neuromech {

/// Task indices of the balance controller (for priority orders).
enum BalanceTask : int { BalanceCom = 0, BalanceSwingFoot = 1, BalanceTorso = 2 };

/// The last stage of the balance controller: maps the desired generalized forces tau [nu] to
/// the forces the actuators really apply (written into out.tau) and optionally their controls
/// (out.excitations, e.g. muscle activations for a muscle-driven simulation). Implementations
/// must not allocate in allocate().
class TorqueAllocation {
  public:
    virtual ~TorqueAllocation() = default;
    virtual void initialize(const Model& model) {}
    /// Number of excitations it writes (0: torques only).
    virtual int numExcitations() const { return 0; }
    /// tauDesired [nu] at the state in in.data; fills out.tau [nu] (and out.excitations).
    virtual void allocate(const ControllerInput& in, const Eigen::VectorXd& tauDesired,
                          ControllerOutput& out) = 0;
};

/// Configuration of BalanceController (filled from python/neuromech/balance.py).
struct BalanceControllerSettings {
    double controlRate = 1000.0;  ///< must equal the simulation's control rate [Hz]
    double delay = 0.060;         ///< task-acceleration delay [s]; delay * rate whole
    PidGains gains;               ///< the one gain set of the three task PIDs
    int swingBody = -1;           ///< swing-foot body (e.g. calcn_l)
    Eigen::Vector3d swingStation = Eigen::Vector3d::Zero();  ///< in its frame [m]
    int torsoBody = -1;                                      ///< torso body
    Eigen::Vector3d torsoStation = Eigen::Vector3d::Zero();  ///< in its frame [m]
    /// Surrogate coefficients b0..b5 (columns) of swing x, y, z, torso x, y, z (rows), ground
    /// frame [m], inputs com_x, com_z [m].
    Eigen::Matrix<double, 6, 6> surrogate = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Vector3d comReference = Eigen::Vector3d::Zero();  ///< CoM target in ground [m]
    /// When true, the horizontal (ground x, z) CoM target moves with the support: it is
    /// comReference plus the displacement of the support points' centroid since the first tick
    /// after reset() (the CoM kept over the same spot of the foot as the platform translates).
    bool comFollowsSupport = false;
    /// With comFollowsSupport: the target follows the support displacement through a critically
    /// damped second-order filter of this time constant T [s] (natural frequency 1/T; the CoM
    /// re-centres over the foot within about 5 T after a translation, as standing humans do,
    /// e.g. Horak & Nashner 1986); 0: it follows at once.
    double comFollowTime = 0.0;
    /// > 0: the horizontal CoM task's acceleration comes from the capture-point law instead of
    /// its PID (Englsberger et al. 2011, "Bipedal walking control based on capture point
    /// dynamics", IROS; capture point of Hof, Gazendam & Sinke 2005): xi = c + c'/w, w =
    /// sqrt(|g|/h) with h the CoM height above the support points, the centre of pressure p = xi -
    /// (r' + k (r - xi))/w toward the CoM target r (with gain k = capturePointGain [-]), clamped
    /// to the support points' (x, z) bounding box shrunk by capturePointCopMargin [m] at the heel
    /// (ground -x), capturePointToeMargin at the toes (+x) and capturePointLateralMargin on both
    /// sides across the foot (z), gives c'' =
    /// w^2 (c - p). c, c' and the box are predicted over the delay (the CoM with the acceleration
    /// being applied, the support at its velocity), so that the law acts on the state its
    /// acceleration will meet. 0: the PID.
    double capturePointGain = 0.0;
    double capturePointCopMargin = 0.02;
    /// The law's CoP margin at the toes (the box's +x side) [m] >= 0 (capturePointCopMargin is the
    /// heel's): the posterior translations carry the CoM toward the toes, where the ideal ankle
    /// strategy leaves 1.9 cm at 12 cm.
    double capturePointToeMargin = 0.02;
    /// The law's CoP margin on both sides across the foot (ground z) [m] >= 0.
    double capturePointLateralMargin = 0.02;
    /// Whether the capture-point law acts along ground z too (false: the PID there).
    bool capturePointLateral = true;
    /// Support-foot points held still by the support-consistent projection (e.g. the five
    /// sphere centres of the right foot).
    std::vector<ContactPoint> supportPoints;
    /// Damping [1/s] >= 0 of the support foot's rotation about ground x, y, z in the
    /// support-consistent constraint (SupportConsistentControl::setSupportDamping): the
    /// controller brakes a foot that rocks on its compliant contacts; zero: it holds the points
    /// at their velocity.
    Eigen::Vector3d supportDamping = Eigen::Vector3d::Zero();
    /// u indices left unactuated; empty: floatingBaseDofs(model).
    std::vector<int> unactuated;
    /// Priority order of the tasks (BalanceTask values, highest first).
    std::vector<int> priority = {BalanceCom, BalanceSwingFoot, BalanceTorso};
    /// Lowest-priority joint posture PD on the actuated coordinates: target [nq] (empty:
    /// disabled), stiffness [1/s^2] and damping [1/s] (joint accelerations per rad, rad/s).
    Eigen::VectorXd postureReference;
    double postureKp = 0.0, postureKd = 0.0;
    /// Symmetric bound on each generalized force [N m] (infinite: none).
    double torqueLimit = 1e300;
    /// Unilateral friction limits on the support (SupportWrenchLimits): when the welded-foot
    /// solution asks a support point to pull or to slide, the smallest change of the task
    /// accelerations (weighted by supportLimitWeights) that the points can carry replaces it.
    bool supportLimits = false;
    /// Pyramid friction coefficient of the support points (|F_x| + |F_z| <= mu F_y).
    double supportFriction = 0.6;
    /// Least normal force of each support point [N] under the limits.
    double supportMinLoad = 0.0;
    /// Weights of the tasks' squared acceleration errors under the limits, by priority rank
    /// (highest first), then the posture task's (unused without it) [1/(m/s^2)^2, posture
    /// 1/(rad/s^2)^2].
    std::vector<double> supportLimitWeights = {1e4, 1e2, 1.0, 1e-2};
};

/// Per-stage wall time accumulated over compute() calls [s] (for the benchmark).
struct BalanceStageTimes {
    double references = 0, pid = 0, operationalSpace = 0, allocation = 0;
    long calls = 0;
};

/// The balance controller; see the file comment.
class BalanceController : public Controller {
  public:
    /// Checks the settings against the model (bodies, sizes, priority permutation, whole number
    /// of delay samples) and sizes every buffer; throws std::invalid_argument / out_of_range.
    BalanceController(ModelPtr model, BalanceControllerSettings settings,
                      std::shared_ptr<TorqueAllocation> allocation = nullptr);
    std::string name() const override { return "balance"; }
    /// Checks that the simulated model has this controller's model's coordinates, speeds and
    /// bodies (counts; throws std::invalid_argument), resets, and initializes its allocation on
    /// its own model (so that a second run of the same controller equals the first).
    void initialize(const Model& model) override;
    /// One tick. Every model quantity (task kinematics, the support points, the dynamics of the
    /// operational-space stage and the allocation's muscle paths) comes from the model the
    /// controller was built for, at the simulated state (q, u): the simulation's kinematics when
    /// it simulates that same model, else the controller's own at that state (a controller whose
    /// model is not the plant, e.g. a nominal body's controller on a varied one). The measured
    /// contact forces, if any, are the plant's. Allocation-free.
    void compute(const ControllerInput& in, ControllerOutput& out) override;
    /// task_<t>_x..z (positions), ref_<t>_x..z (references) for t = com, swing_foot, torso
    /// (ground [m]), acc_<t>_x..z (the applied, delayed task accelerations [m/s^2]), and
    /// cop_demand_x, cop_demand_z, cop_margin: the centre of pressure of the support forces that
    /// the operational-space solution assumes (ground [m]; NaN when they do not push) and its
    /// signed distance inside the support points' ground (x, z) bounding box [m] (negative: the
    /// solution needs a pull or a moment that the foot's unilateral contact cannot give, so the
    /// foot will tip), of the limited solution when supportLimits is on; support_limited: 1 when
    /// the support limits changed that tick's solution, else 0.
    std::vector<std::string> signalNames() const override;
    void signals(Eigen::Ref<Eigen::VectorXd> out) const override;

    /// Changes the priority order (a permutation of 0, 1, 2); allocation-free.
    void setPriorityOrder(const std::vector<int>& order);
    /// Integrals, delay line and timers back to their start.
    void reset();

    const BalanceControllerSettings& settings() const { return s_; }
    /// Surrogate outputs [6] at a CoM ground projection (X, Y) [m].
    Eigen::Matrix<double, 6, 1> evaluateSurrogate(double X, double Y) const;
    /// Of the last tick: references [9] (CoM, swing, torso; ground [m]), task positions [9],
    /// commanded (undelayed) and applied (delayed) task accelerations [9] [m/s^2], the desired
    /// torques [nu] before allocation.
    const Eigen::VectorXd& references() const { return ref_; }
    /// Reference rates [9] [m/s] (support centroid velocity; surrogate chain rule).
    const Eigen::VectorXd& referenceRates() const { return refRate_; }
    const Eigen::VectorXd& taskPositions() const { return pos_; }
    const Eigen::VectorXd& commandedAccelerations() const { return cmd_; }
    const Eigen::VectorXd& appliedAccelerations() const { return applied_; }
    const Eigen::VectorXd& desiredTorque() const { return tauDesired_; }
    const BalanceStageTimes& stageTimes() const { return times_; }
    /// Of the last tick: the demanded centre of pressure (x, z) [m, ground] and its margin inside
    /// the support's bounding box [m] (see signalNames()).
    const Eigen::Vector2d& copDemand() const { return copDemand_; }
    double copMargin() const { return copMargin_; }
    /// Whether the support limits changed the last tick's solution (false when disabled).
    bool supportLimited() const { return limits_ && limits_->limited(); }
    /// The support limits (null when disabled).
    const SupportWrenchLimits* supportLimits() const { return limits_.get(); }
    const SupportConsistentControl& operationalSpace() const { return *osc_; }
    int delaySamples() const { return delay_.delaySamples(); }

  private:
    ModelPtr model_;
    // Kinematics of model_ at the simulated state when the simulation runs another model.
    std::unique_ptr<Data> ownData_;
    BalanceControllerSettings s_;
    std::shared_ptr<TorqueAllocation> allocation_;
    std::unique_ptr<ComTask> com_;
    std::unique_ptr<StationTask> swing_, torso_;
    std::unique_ptr<PostureTask> posture_;
    std::unique_ptr<SupportConsistentControl> osc_;
    std::unique_ptr<SupportWrenchLimits> limits_;
    std::vector<Task*> tasks_;
    std::vector<Eigen::VectorXd> xdd_;
    std::vector<int> order_;
    std::vector<Pid> pids_;
    DelayLine delay_;
    Eigen::VectorXd ref_, refRate_, pos_, vel_, cmd_, applied_, tauDesired_, postureRef_;
    Eigen::Vector3d centroid0_ = Eigen::Vector3d::Zero();
    Eigen::Vector2d follow_ = Eigen::Vector2d::Zero(), followRate_ = Eigen::Vector2d::Zero();
    bool haveCentroid_ = false;
    BalanceStageTimes times_;
    Eigen::Vector2d copDemand_ = Eigen::Vector2d::Zero();
    double copMargin_ = 0.0;
    // The support points of this tick, filled once at its start (computeSupport): ground
    // positions, their centroid, the centroid's velocity (only when the CoM follower or the
    // capture-point law needs it) and the positions' bounding box.
    std::vector<Eigen::Vector3d> supportPos_;
    Eigen::Vector3d supportCentroid_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d supportVelocity_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d supportLo_ = Eigen::Vector3d::Zero(), supportHi_ = Eigen::Vector3d::Zero();
    void computeSupport(const Model& m, const Data& data);
    /// The demanded CoP and its margin from the operational-space contact forces.
    void computeCopDemand();
    // Replaces the horizontal CoM command by the capture-point law (capturePointGain > 0).
    void applyCapturePointLaw(const Model& m);
};

}  // namespace neuromech
