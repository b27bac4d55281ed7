#pragma once
/// @file muscle_driven_closed_loop.hpp
/// The closed loop of closed_loop_simulation.hpp on a muscle-driven model: the controller's
/// excitations (ControllerOutput::excitations, one per muscle, held between control ticks)
/// drive the muscles' activation dynamics and fiber states, integrated with q and u by the same
/// error-controlled integrator; the muscles' tendon forces, the contact forces and the body loads
/// enter the rigid-body dynamics through the force hook of computeMuscleDrivenDerivative
/// (muscle_driven_dynamics.hpp); the controller's torques are added as generalized forces
/// (reserve actuators; zero when it drives muscles only). Same settings, statuses, recording and
/// partial results as ClosedLoopSimulation; the recorded states after q and u are the
/// activations and fiber states, named "<muscle>.activation", "<muscle>.fiber_length".
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "neuromech/sim/closed_loop_simulation.hpp"
#include "neuromech/sim/muscle_driven_dynamics.hpp"

namespace neuromech {

/// A closed-loop simulation of a muscle-driven model with optional contact.
/// System state y = x of MuscleDrivenModel: [q; u; activations; fiber states].
class MuscleDrivenClosedLoop : public ClosedLoopSimulation {
  public:
    /// `contact` and `controller` may be null (no contact; zero excitations). Throws
    /// std::invalid_argument if `muscles` is null or the contact set does not fit its model.
    MuscleDrivenClosedLoop(std::shared_ptr<const MuscleDrivenModel> muscles,
                           std::shared_ptr<const ContactSet> contact,
                           std::shared_ptr<Controller> controller);

    int stateSize() const override { return muscles_->numStates(); }
    /// The model's legacy state names (<coordinate>, <coordinate>_u, <muscle>.activation, ...).
    std::vector<std::string> stateNames() const override;
    int numExcitations() const override { return muscles_->numMuscles(); }
    /// The muscle-driven model's locked coordinates (their speeds stay zero).
    const std::vector<int>& lockedCoordinates() const override {
        return muscles_->lockedCoordinates();
    }
    /// "<muscle>.excitation" per muscle.
    std::vector<std::string> excitationNames() const override;
    /// initialState(q0, u0, {}): the muscles at their default activations.
    Eigen::VectorXd initialState(const Eigen::VectorXd& q0, const Eigen::VectorXd& u0) override;
    /// The state at (q0, u0) (locked coordinates' speeds zeroed) with activations
    /// `activations` [muscles] in [0, 1] (empty: each muscle's default_activation) and every
    /// compliant fiber at its fiber-tendon equilibrium there (equilibrateMuscles). Throws
    /// std::invalid_argument for wrong sizes or a muscle without equilibrium.
    Eigen::VectorXd initialState(const Eigen::VectorXd& q0, const Eigen::VectorXd& u0,
                                 const Eigen::VectorXd& activations);
    /// xdot = computeMuscleDrivenDerivative(t, y, controls.excitations) with controls.tau,
    /// contact and loads through its force hook.
    void computeStateDerivative(double t, const Eigen::VectorXd& y,
                                const ControllerOutput& controls, Eigen::VectorXd& ydot) override;

    const MuscleDrivenModel& muscleModel() const { return *muscles_; }
    /// The muscles' quantities at the last derivative evaluation.
    const MuscleDrivenData& muscleData() const { return ws_; }

  private:
    std::shared_ptr<const MuscleDrivenModel> muscles_;
    MuscleDrivenData ws_;
    const ControllerOutput* held_ = nullptr;  // the controls of the current evaluation
    AppliedForceFunction hook_;
};

}  // namespace neuromech
