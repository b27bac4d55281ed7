#pragma once
/// @file closed_loop_simulation.hpp
/// Forward simulation with a controller in the loop: the controller runs at a fixed control
/// rate and its outputs are held (zero-order hold) while the error-controlled integrator
/// (integrator.hpp) advances the multibody state with contact; states, controls, contact
/// outputs and the mass center are recorded as named columns; a run ends with a status (done,
/// fell, blew up, controller failed) and keeps what it recorded.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <memory>
#include <string>
#include <vector>

#include "neuromech/contact/body_load.hpp"
#include "neuromech/contact/contact_force_jacobian.hpp"
#include "neuromech/contact/contact_set.hpp"
#include "neuromech/control/controller.hpp"
#include "neuromech/sim/integrator.hpp"

namespace neuromech {

/// How a run ended.
enum class SimulationStatus {
    Completed,          ///< reached the final time
    Fell,               ///< the watched body went below the fall height
    BlewUp,             ///< a state or derivative became non-finite or exceeded the threshold
    IntegrationFailed,  ///< step size below the minimum or too many steps
    ControllerFailed,   ///< the controller threw or returned a non-finite value
};
/// "completed", "fell", "blew_up", "integration_failed", "controller_failed".
const char* simulationStatusName(SimulationStatus s);

/// How a closed-loop run advances the state between control ticks.
enum class IntegrationMethod {
    /// Explicit Dormand-Prince 5(4) (integrator.hpp); on stiff contacts its step is
    /// stability-limited (~35 us for a foot in stick friction).
    DormandPrince45,
    /// ROS2 (rosenbrock2.hpp), linearly implicit in the contact forces (their Jacobian,
    /// contact_force_jacobian.hpp, with the mass matrix); the rest of the dynamics explicit.
    Rosenbrock2,
};
/// "dormand_prince45", "rosenbrock2".
const char* integrationMethodName(IntegrationMethod m);

/// Settings of a closed-loop run.
struct ClosedLoopSettings {
    double duration = 1.0;          ///< [s], > 0
    double controlRate = 1000.0;    ///< controller calls per second [Hz], > 0
    int recordEvery = 1;            ///< record every n-th control tick (and the last), >= 1
    IntegratorSettings integrator;  ///< error control within each control period
    IntegrationMethod method = IntegrationMethod::DormandPrince45;  ///< the integrator
    /// Fall detection: the run stops when the origin of `fallBody` is lower than `fallHeight`
    /// [m] along -gravity. Disabled when fallBody is empty.
    std::string fallBody;
    double fallHeight = 0.0;
    /// Fall detection by contact: the run stops when contact group `fallContactGroup` (e.g. the
    /// support foot, "foot_r") has carried no load along -gravity (below 1 N) at every control
    /// tick for `fallContactTime` [s] (> 0). Disabled when empty.
    std::string fallContactGroup;
    double fallContactTime = 0.05;
};

/// Recorded time series and the ending.
struct ClosedLoopResult {
    SimulationStatus status = SimulationStatus::Completed;
    std::string message;                            ///< what ended the run ("" when completed)
    double endTime = 0.0;                           ///< time of the last state reached [s]
    std::vector<std::string> columns;               ///< "time", q names, "<q>_u", "<q>_tau", ...
    Eigen::MatrixXd values;                         ///< [records x columns]
    Eigen::VectorXd finalQ, finalU;                 ///< state at endTime
    Eigen::VectorXd finalState;                     ///< the whole system state y at endTime
    long steps = 0, rejected = 0, evaluations = 0;  ///< integrator totals
};

/// A closed-loop simulation of a torque-driven multibody model with optional contact.
/// System state y = [q; u] (stateSize() = nq + nu). Extension point: a muscle-driven system
/// (muscle_driven_closed_loop.hpp) derives from this class and appends its states
/// (activations, fiber lengths) through the virtual stateSize / stateNames / initialState /
/// computeStateDerivative, reading the excitations that the controller wrote into
/// ControllerOutput::excitations. Recorded columns: "time", q names, "<q>_u", "<q>_tau", the
/// excitations (excitationNames()), the states after q and u (named by stateNames()), per
/// contact group "<group>_force_x".. "_moment_".. "_cop_", "surface_position_x".. and
/// "surface_velocity_x".., "surface_acceleration_x".., "com_x".. "com_z", then the controller's
/// signals (Controller::signalNames).
class ClosedLoopSimulation {
  public:
    /// `contact` and `controller` may be null (no contact; zero controls). Throws
    /// std::invalid_argument for models with Ball or Free joints (their qdot != u).
    ClosedLoopSimulation(ModelPtr model, std::shared_ptr<const ContactSet> contact,
                         std::shared_ptr<Controller> controller);
    virtual ~ClosedLoopSimulation() = default;

    /// Runs from (q0, u0) at t = 0, the other states from initialState(q0, u0). Bad settings
    /// (control rate <= 0, ...) throw std::invalid_argument; failures during the run end it
    /// with a status instead.
    ClosedLoopResult run(const Eigen::VectorXd& q0, const Eigen::VectorXd& u0,
                         const ClosedLoopSettings& settings);
    /// Runs from the whole system state y0 [stateSize()] at t = 0; as run().
    ClosedLoopResult runFrom(const Eigen::VectorXd& y0, const ClosedLoopSettings& settings);

    /// The system state at (q0, u0) that run() starts from ([q0; u0] here).
    virtual Eigen::VectorXd initialState(const Eigen::VectorXd& q0, const Eigen::VectorXd& u0);
    /// Names of the excitation columns ("excitation_<i>" here).
    virtual std::vector<std::string> excitationNames() const;

    /// Size of the system state y.
    virtual int stateSize() const { return model_->nq() + model_->nu(); }
    /// Names of the components of y (for messages).
    virtual std::vector<std::string> stateNames() const;
    /// Number of excitations the controller must produce (0: torque-driven).
    virtual int numExcitations() const { return 0; }
    /// ydot = f(t, y) with the held controls. Uses the simulation's Data and ContactData.
    virtual void computeStateDerivative(double t, const Eigen::VectorXd& y,
                                        const ControllerOutput& controls, Eigen::VectorXd& ydot);

    /// Coordinates held at zero speed by the dynamics (none here; the muscle-driven model's
    /// locked coordinates), sorted.
    virtual const std::vector<int>& lockedCoordinates() const;

    /// Adds a load applied at every derivative evaluation (measured external loads, a
    /// spring-damper to a trajectory). Throws std::invalid_argument if null.
    void addLoad(std::shared_ptr<const BodyLoad> load);

    const Model& model() const { return *model_; }
    const ContactSet* contact() const { return contact_.get(); }

  protected:
    /// The linear system of the Rosenbrock2 method at state y and gamma h = gh [s]: forms and
    /// factors M - gh dQ/du - gh^2 dQ/dq (the Jacobian of the contact forces and of the model's
    /// passive coordinate forces; locked rows identity), and
    /// fills ft [stateSize()] with df/dt: zero but for M^-1 dQ/dt (the support surface's motion).
    void prepareImplicit(double t, const Eigen::VectorXd& y, double gh, Eigen::VectorXd& ft);
    /// Overwrites r [stateSize()] with (I - gh W)^-1 r for the W of prepareImplicit: W has the
    /// blocks dqdot/du = I, dudot/dq = M^-1 dQ/dq, dudot/du = M^-1 dQ/du, and zero elsewhere.
    void solveImplicit(Eigen::VectorXd& r);

    ModelPtr model_;
    std::shared_ptr<const ContactSet> contact_;
    std::shared_ptr<Controller> controller_;
    std::vector<std::shared_ptr<const BodyLoad>> loads_;
    Data data_;
    ContactData contactData_;
    BodyForces bodyForces_;
    // Rosenbrock2 workspace.
    ContactForceJacobianData contactJacobian_;
    Eigen::MatrixXd implicitM_, implicitMLocked_, dQdq_, dQdu_, implicitS_;
    Eigen::PartialPivLU<Eigen::MatrixXd> implicitLU_;
    Eigen::LLT<Eigen::MatrixXd> implicitLLT_;
    Eigen::VectorXd implicitRhs_, implicitKu_, dQdt_;
    double implicitGH_ = 0.0;
};

}  // namespace neuromech
