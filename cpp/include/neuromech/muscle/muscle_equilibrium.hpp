#pragma once
/// @file muscle_equilibrium.hpp
/// What the Hill-type muscle models compute, shared by the three families: the state of a
/// muscle-tendon unit (MTU) at one instant (MuscleState, OpenSim's MuscleLengthInfo,
/// FiberVelocityInfo and MuscleDynamicsInfo in one), the fiber-tendon equilibrium
/// (EquilibriumResult, OpenSim's computeInitialFiberEquilibrium as called by
/// Model::equilibrateMuscles), the constant-thickness pennation model, and MuscleSet: the
/// muscles of a model, compiled, with batched equilibrium and activation derivatives.
///
/// Inputs everywhere: activation a (dimensionless), MTU length l_MT [m] and MTU lengthening speed
/// v_MT [m/s] (the path's length and speed), and for MuscleSet::state the fiber state variable
/// (fiber length [m] for Thelen and Millard, normalized tendon force for De Groote).
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "neuromech/muscle/muscle_spec.hpp"

namespace neuromech {

struct ModelSpec;

/// The state of a muscle-tendon unit at one instant, as OpenSim reports it once a state is
/// realized to Dynamics. Lengths [m], velocities [m/s] (positive lengthening), angles [rad],
/// forces [N] (positive in tension), multipliers dimensionless.
struct MuscleState {
    double activation = 0;                   ///< activation used (clamped as the model does)
    double fiberLength = 0;                  ///< l_M [m]
    double normFiberLength = 0;              ///< l_M / l_M^opt
    double pennationAngle = 0;               ///< alpha [rad]
    double fiberLengthAlongTendon = 0;       ///< l_M cos(alpha) [m]
    double tendonLength = 0;                 ///< l_T [m]
    double normTendonLength = 0;             ///< l_T / l_T^slack (tendon strain + 1)
    double fiberVelocity = 0;                ///< dl_M/dt [m/s]
    double normFiberVelocity = 0;            ///< (dl_M/dt) / (v_max l_M^opt)
    double fiberVelocityAlongTendon = 0;     ///< [m/s]
    double pennationAngularVelocity = 0;     ///< [rad/s]
    double tendonVelocity = 0;               ///< dl_T/dt [m/s]
    double activeForceLengthMultiplier = 0;  ///< f_L
    double passiveForceMultiplier = 0;       ///< f_PE
    double forceVelocityMultiplier = 0;      ///< f_V
    double normTendonForce = 0;              ///< f_T = F_T / F_max
    double activeFiberForce = 0;             ///< F_max a f_L f_V [N]
    double passiveFiberForce = 0;            ///< elastic + damping [N]
    double fiberDampingForce = 0;            ///< F_max beta v_norm [N] (part of passiveFiberForce)
    double fiberForce = 0;                   ///< active + passive [N]
    double fiberForceAlongTendon = 0;        ///< fiberForce cos(alpha) [N]
    double tendonForce = 0;                  ///< F_T [N]: the force the MTU applies to the bones
    bool fiberClamped = false;  ///< fiber at its minimum length and shortening (no force)
};

enum class EquilibriumStatus {
    Converged,          ///< fiber and tendon forces agree within the tolerance
    FiberAtLowerBound,  ///< fiber at its minimum length (OpenSim warns and uses it)
    RigidTendon,        ///< nothing to solve: the fiber state follows from the MTU length
    Failed,             ///< no equilibrium (OpenSim throws MuscleCannotEquilibrate)
};
const char* equilibriumStatusName(EquilibriumStatus s);

/// The result of a fiber-tendon equilibrium.
struct EquilibriumResult {
    EquilibriumStatus status = EquilibriumStatus::Failed;
    int iterations = 0;
    double residual = std::numeric_limits<double>::quiet_NaN();  ///< force error [N]
    /// The model's fiber state variable at equilibrium: fiber length [m] (Thelen, Millard) or
    /// normalized tendon force (De Groote); NaN for a rigid tendon or a failure.
    double fiberStateValue = std::numeric_limits<double>::quiet_NaN();
    MuscleState state;    ///< the muscle at the equilibrium state (NaN fields if Failed)
    std::string message;  ///< why it failed
};

/// Options of the equilibrium.
struct EquilibriumOptions {
    /// Millard only. false (default) is what OpenSim 4.6 computes: equilibrateMuscles calls
    /// Millard2012EquilibriumMuscle::computeFiberEquilibrium(s, false), a static solution (zero
    /// fiber velocity during the solve), after which the state's fiber velocity follows from the
    /// damped force balance. OpenSim's computeFiberEquilibrium(s, true) is static too: it passes
    /// solveForVelocity on as estimateMuscleFiberState's `staticSolution` argument. true here
    /// runs the velocity branch estimateMuscleFiberState was written with (MTU speed shared
    /// between fiber and tendon by their stiffnesses, Millard et al. 2013 eq. A6), which OpenSim
    /// never reaches; not compared with OpenSim, and its fixed-point Newton iteration can fail to
    /// converge for fast shortening at low activation.
    /// Thelen's equilibrium always uses the MTU speed (OpenSim has no option); De Groote's uses
    /// zero tendon velocity (fiber velocity along the tendon = MTU speed).
    bool millardSolveForVelocity = false;
};

/// OpenSim's MuscleFixedWidthPennationModel: the fiber keeps a constant thickness
/// h = l_M^opt sin(alpha_opt) ("muscle width"), so sin(alpha) = h / l_M, capped at the maximum
/// pennation angle; the fiber is never shorter than h / sin(alpha_max) (0.01 l_M^opt when the
/// maximum angle is zero). Zajac (1989), constant-thickness (planar, fixed-width) pennation.
// Zajac FE (1989) Crit Rev Biomed Eng 17:359-411.
struct FixedWidthPennation {
    FixedWidthPennation() = default;
    FixedWidthPennation(double optimalFiberLength, double pennationAtOptimal, double maxPennation);
    double height = 0;            ///< h [m]
    double optimalPennation = 0;  ///< alpha_opt [rad]
    double maxPennation = 0;      ///< alpha_max [rad]
    double maxSinPennation = 0;
    double minFiberLength = 0;             ///< [m]
    double minFiberLengthAlongTendon = 0;  ///< [m]
    /// alpha(l_M) [rad]: asin(h / l_M), alpha_max below the minimum length, 0 when alpha_opt = 0.
    double pennationAngle(double fiberLength) const;
    /// l_M from the MTU and tendon lengths: sqrt(h^2 + (l_MT - l_T)^2), or the minimum length.
    double fiberLength(double mtuLength, double tendonLength) const;
    /// d alpha / d l_M [rad/m] (requires l_M > h).
    double dPennationDFiberLength(double fiberLength) const;
    /// d alpha / dt = -(v_M / l_M) tan(alpha) [rad/s] (0 when alpha_opt = 0).
    double pennationAngularVelocity(double tanPennation, double fiberLength,
                                    double fiberVelocity) const;
};

/// The muscles of a model, compiled (curves built once); immutable and thread-safe. Order:
/// the order of the file's force elements (ForceSet, then <components>).
class MuscleSet {
  public:
    /// Compiles the given muscles; throws std::invalid_argument naming the muscle at fault.
    explicit MuscleSet(const std::vector<MuscleSpec>& specs);
    /// Reads and compiles every muscle of the model (readMuscles).
    explicit MuscleSet(const ModelSpec& spec);
    ~MuscleSet();
    MuscleSet(const MuscleSet&);
    MuscleSet& operator=(const MuscleSet&);

    int size() const;
    const std::vector<std::string>& names() const;
    const MuscleSpec& spec(int i) const;
    /// Index of the muscle named `name`; throws std::out_of_range.
    int index(const std::string& name) const;
    /// Smallest fiber length the model allows [m] (Thelen: pennation bound; Millard: also the
    /// active force-length curve's minimum; De Groote: none, 0).
    double minimumFiberLength(int i) const;

    /// Fiber-tendon equilibrium of muscle i at activation a, MTU length and lengthening speed.
    /// Failures are reported in the status, never thrown.
    EquilibriumResult equilibrium(int i, double activation, double mtuLength, double mtuSpeed,
                                  const EquilibriumOptions& options = {}) const;
    /// The state of muscle i at the given fiber state variable (fiber length [m] for Thelen and
    /// Millard, normalized tendon force for De Groote; ignored for a rigid tendon). Throws
    /// std::invalid_argument when the model cannot evaluate it (e.g. Millard's damped fiber
    /// velocity does not converge).
    MuscleState state(int i, double activation, double mtuLength, double mtuSpeed,
                      double fiberStateValue) const;
    /// da/dt [1/s] of muscle i at excitation u and activation a (0 when the muscle ignores
    /// activation dynamics).
    double activationDerivative(int i, double excitation, double activation) const;
    /// Batched: da/dt for every muscle, excitation and activation of size size().
    Eigen::VectorXd activationDerivatives(const Eigen::VectorXd& excitations,
                                          const Eigen::VectorXd& activations) const;

  private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace neuromech
