#pragma once
/// @file closed_loop_simulation.hpp
/// Forward simulation with a controller in the loop: the controller runs at a fixed control
/// rate and its outputs are held (zero-order hold) while the error-controlled integrator
/// (integrator.hpp) advances the multibody state with contact; states, controls, contact
/// outputs and the mass center are recorded as named columns; a run ends with a status (done,
/// fell, blew up, controller failed) and keeps what it recorded.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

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

/// Settings of a closed-loop run.
struct ClosedLoopSettings {
    double duration = 1.0;          ///< [s], > 0
    double controlRate = 1000.0;    ///< controller calls per second [Hz], > 0
    int recordEvery = 1;            ///< record every n-th control tick (and the last), >= 1
    IntegratorSettings integrator;  ///< error control within each control period
    /// Fall detection: the run stops when the origin of `fallBody` is lower than `fallHeight`
    /// [m] along -gravity. Disabled when fallBody is empty.
    std::string fallBody;
    double fallHeight = 0.0;
};

/// Recorded time series and the ending.
struct ClosedLoopResult {
    SimulationStatus status = SimulationStatus::Completed;
    std::string message;                            ///< what ended the run ("" when completed)
    double endTime = 0.0;                           ///< time of the last state reached [s]
    std::vector<std::string> columns;               ///< "time", q names, "<q>_u", "<q>_tau", ...
    Eigen::MatrixXd values;                         ///< [records x columns]
    Eigen::VectorXd finalQ, finalU;                 ///< state at endTime
    long steps = 0, rejected = 0, evaluations = 0;  ///< integrator totals
};

/// A closed-loop simulation of a torque-driven multibody model with optional contact.
/// System state y = [q; u] (stateSize() = nq + nu). Extension point: a muscle-driven system
/// derives from this class and appends its states (activations, fiber lengths) through the
/// virtual stateSize / stateNames / computeStateDerivative, reading the excitations that the
/// controller wrote into ControllerOutput::excitations.
class ClosedLoopSimulation {
  public:
    /// `contact` and `controller` may be null (no contact; zero controls). Throws
    /// std::invalid_argument for models with Ball or Free joints (their qdot != u).
    ClosedLoopSimulation(ModelPtr model, std::shared_ptr<const ContactSet> contact,
                         std::shared_ptr<Controller> controller);
    virtual ~ClosedLoopSimulation() = default;

    /// Runs from (q0, u0) at t = 0. Bad settings (control rate <= 0, ...) throw
    /// std::invalid_argument; failures during the run end it with a status instead.
    ClosedLoopResult run(const Eigen::VectorXd& q0, const Eigen::VectorXd& u0,
                         const ClosedLoopSettings& settings);

    /// Size of the system state y.
    virtual int stateSize() const { return model_->nq() + model_->nu(); }
    /// Names of the components of y (for messages).
    virtual std::vector<std::string> stateNames() const;
    /// Number of excitations the controller must produce (0: torque-driven).
    virtual int numExcitations() const { return 0; }
    /// ydot = f(t, y) with the held controls. Uses the simulation's Data and ContactData.
    virtual void computeStateDerivative(double t, const Eigen::VectorXd& y,
                                        const ControllerOutput& controls, Eigen::VectorXd& ydot);

    const Model& model() const { return *model_; }
    const ContactSet* contact() const { return contact_.get(); }

  protected:
    ModelPtr model_;
    std::shared_ptr<const ContactSet> contact_;
    std::shared_ptr<Controller> controller_;
    Data data_;
    ContactData contactData_;
    BodyForces bodyForces_;
};

}  // namespace neuromech
