#pragma once
/// @file muscle_driven_dynamics.hpp
/// Muscle-driven forward dynamics: the state x = (q, u, activations, fiber states) of a model
/// whose actuators are Hill-type muscle-tendon units, the controls (one excitation per muscle),
/// and the time derivative xdot = f(t, x, e) as OpenSim's ForwardTool integrates it:
///   qdot = u,  udot = M^-1 (R^T F_T - b - g + tau_extra + J^T F_extra),
///   adot = activation dynamics (e, a),  fiber state rate from the muscle model,
/// with F_T the tendon forces of the muscles at (a, l_MT(q), v_MT(q, u), fiber state), R the
/// moment-arm matrix of their paths (r = -dl/du, so R^T F_T is the generalized force of the
/// tensions), and an optional hook that adds other generalized and body forces (contact,
/// external loads, reserve actuators).
///
/// Locked coordinates (<locked>true</locked> in the .osim, CoordinateSpec::locked) stay in x but
/// carry no dynamics, as OpenSim's coordinate locking constraint makes them: their qdot and
/// udot are zero, their speed is taken as zero in the kinematics (paths, hook, dynamics) and
/// their value is the one in x (the value they are locked at); the free coordinates'
/// accelerations solve M_FF udot_F = (tau - b - g + J^T F_ext)_F, the equations of the tree with
/// those joints welded (the same numbers as a model reduced by lockCoordinates).
///
/// The derivative is a pure function of (t, x, e) (and the hook): it keeps nothing between calls
/// except scratch in its workspace, so finite differences of it are exact differences of the
/// model (for predictive simulation). Its own code allocates nothing once the workspace is made;
/// the PathSet calls it makes still do (measured per call: arm26 126, gait10dof18musc 147,
/// gait2392 639 heap allocations, all in PathSet::computeMomentArms, which syncs and realizes the
/// Simbody state and builds a row per path, and in the wrapped paths' lengths).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "neuromech/multibody/data.hpp"
#include "neuromech/muscle/geometry_path.hpp"
#include "neuromech/muscle/muscle_equilibrium.hpp"

namespace neuromech {

/// What the state of a muscle's fiber is: none (rigid tendon), the fiber length [m] (Thelen,
/// Millard), the normalized tendon force (De Groote, compliant tendon).
enum class FiberStateKind { None, FiberLength, NormalizedTendonForce };

/// A model with its muscles, compiled, and the layout of the state vector. Immutable (its
/// PathSet is copied into every workspace, whose scratch it uses).
///
/// State layout: x = [q (nq), u (nu), activations (muscles with activation dynamics, in
/// muscle order), fiber states (muscles with a compliant tendon, in muscle order)]. Controls:
/// one excitation per muscle, in muscle order (a muscle that ignores activation dynamics uses
/// its excitation as activation).
class MuscleDrivenModel {
  public:
    /// Every muscle of the model (readMuscles). Throws std::invalid_argument for what the
    /// dynamics does not support: coupler constraints, Ball and Free joints (their qdot is not
    /// u), De Groote muscles in implicit tendon mode. Locked coordinates are held (file comment).
    explicit MuscleDrivenModel(ModelPtr model);
    /// The given muscles (e.g. a subset, or modified parameters) over `model`.
    MuscleDrivenModel(ModelPtr model, const std::vector<MuscleSpec>& muscles);

    const Model& model() const { return *model_; }
    const ModelPtr& modelPtr() const { return model_; }
    const MuscleSet& muscles() const { return muscles_; }
    /// The muscles' paths (PathSet order = muscle order).
    const PathSet& paths() const { return paths_; }
    int numMuscles() const { return muscles_.size(); }
    int nq() const { return model_->nq(); }
    int nu() const { return model_->nu(); }
    /// Size of x.
    int numStates() const { return numStates_; }
    /// u indices of the locked coordinates (held at their value in x, zero speed), ascending.
    const std::vector<int>& lockedCoordinates() const { return locked_; }
    /// u indices of the other coordinates, ascending.
    const std::vector<int>& freeCoordinates() const { return free_; }
    /// Index in x of muscle i's activation, or -1 when it ignores activation dynamics.
    int activationIndex(int muscle) const { return activationIndex_.at(muscle); }
    /// Index in x of muscle i's fiber state, or -1 for a rigid tendon.
    int fiberStateIndex(int muscle) const { return fiberIndex_.at(muscle); }
    FiberStateKind fiberStateKind(int muscle) const { return fiberKind_.at(muscle); }
    /// OpenSim 4.x state names, in x order: /jointset/<joint>/<coordinate>/value and /speed,
    /// /forceset/<muscle>/activation, /forceset/<muscle>/fiber_length or
    /// normalized_tendon_force (also for muscles listed under <components>, which OpenSim names
    /// /<muscle>/...).
    const std::vector<std::string>& stateNames() const { return stateNames_; }
    /// OpenSim 3.x names of the same states: <coordinate>, <coordinate>_u,
    /// <muscle>.activation, <muscle>.fiber_length (or .normalized_tendon_force).
    const std::vector<std::string>& legacyStateNames() const { return legacyNames_; }
    /// The model's default state: default q and u, each muscle's default_activation and
    /// default_fiber_length (De Groote: default_normalized_tendon_force), as OpenSim's
    /// initSystem gives it before any equilibrium.
    Eigen::VectorXd defaultState() const;

  private:
    ModelPtr model_;
    MuscleSet muscles_;
    PathSet paths_;
    int numStates_ = 0;
    std::vector<int> locked_, free_;
    std::vector<int> activationIndex_, fiberIndex_;
    std::vector<FiberStateKind> fiberKind_;
    std::vector<std::string> stateNames_, legacyNames_;
};

/// Forces other than the muscles', added at each derivative evaluation: called with the time,
/// the model and the workspace's Data at (q, u) (kinematics set), it adds generalized forces
/// [nu] (units of the coordinates) into `generalizedForces` and body spatial forces into
/// `bodyForces` ([nb x 6]: torque [N m]; force [N], in ground, at each body origin; row 0 =
/// ground ignored; see addPointForce in dynamics.hpp). Both arrive zeroed. It must not keep state
/// between calls if the derivative is to stay pure.
using AppliedForceFunction =
    std::function<void(double t, const Model& model, const Data& data,
                       Eigen::Ref<Eigen::VectorXd> generalizedForces, BodyForces& bodyForces)>;

/// Workspace of computeMuscleDrivenDerivative for one MuscleDrivenModel (one per thread). After
/// a call it holds the muscles' quantities at that (t, x, e).
struct MuscleDrivenData {
    explicit MuscleDrivenData(const MuscleDrivenModel& model);
    Data data;                    ///< multibody workspace at (q, u)
    PathSet paths;                ///< a copy of the model's paths (their scratch is per thread)
    Eigen::VectorXd lengths;      ///< MTU lengths l_MT [m] [nm]
    Eigen::VectorXd speeds;       ///< MTU lengthening speeds v_MT = -R u [m/s] [nm]
    Eigen::MatrixXd momentArms;   ///< R [nm x nu] [m or dimensionless]
    Eigen::VectorXd activations;  ///< activation used by each muscle [nm]
    Eigen::VectorXd tensions;     ///< tendon forces F_T [N] [nm] (0 for muscles not applying force)
    std::vector<MuscleState> muscleStates;     ///< full state of each muscle [nm]
    Eigen::VectorXd muscleGeneralizedForces;   ///< R^T F_T [nu]
    Eigen::VectorXd generalizedForces;         ///< all applied generalized forces [nu]
    Eigen::VectorXd appliedGeneralizedForces;  ///< the hook's generalized forces [nu]
    BodyForces appliedBodyForces;              ///< the hook's body forces [nb x 6]
    Eigen::VectorXd speedsUsed;  ///< u of x with the locked coordinates' speeds zeroed [nu]
    // Scratch of the locked-coordinate dynamics (sized for the free coordinates).
    Eigen::VectorXd zeroAccelerations, rhsFree, qddFree;
    Eigen::MatrixXd massFree;
    Eigen::LDLT<Eigen::MatrixXd> massFreeFactor;
};

/// The muscles at state x: fills ws.lengths, speeds, momentArms, activations, muscleStates,
/// tensions and muscleGeneralizedForces (R^T F_T), with the kinematics of (q, u) in ws.data, and
/// writes the activation and fiber-state rates into the matching entries of `xdot` (the rest of
/// xdot is left alone). Errors as computeMuscleDrivenDerivative.
void computeMuscleTensions(const MuscleDrivenModel& model, MuscleDrivenData& ws, double t,
                           Eigen::Ref<const Eigen::VectorXd> x,
                           Eigen::Ref<const Eigen::VectorXd> excitations,
                           Eigen::Ref<Eigen::VectorXd> xdot);

/// xdot = f(t, x, e) (see the file comment) into `xdot` [numStates()]; `excitations` [nm].
/// Fills `ws` with the muscles' lengths, moment arms, states and forces at x. Throws
/// std::invalid_argument for wrong sizes, and SimulationError (integrator.hpp; time t, the state
/// index and name of the muscle's fiber state) when a muscle cannot be evaluated (e.g.
/// Millard's damped fiber velocity does not converge).
void computeMuscleDrivenDerivative(const MuscleDrivenModel& model, MuscleDrivenData& ws, double t,
                                   Eigen::Ref<const Eigen::VectorXd> x,
                                   Eigen::Ref<const Eigen::VectorXd> excitations,
                                   Eigen::Ref<Eigen::VectorXd> xdot,
                                   const AppliedForceFunction* applied = nullptr);

/// Replaces the fiber states in x by the fiber-tendon equilibrium of each compliant muscle at
/// the pose, speeds and activations of x (OpenSim's Model::equilibrateMuscles, as ForwardTool's
/// solve_for_equilibrium_for_auxiliary_states does); muscles without activation dynamics use
/// their excitation [nm]. Throws std::invalid_argument naming a muscle whose equilibrium fails.
void equilibrateMuscles(const MuscleDrivenModel& model, MuscleDrivenData& ws,
                        Eigen::Ref<Eigen::VectorXd> x,
                        Eigen::Ref<const Eigen::VectorXd> excitations);

}  // namespace neuromech
