#pragma once
/// @file controller.hpp
/// The interface every controller in the closed loop implements (sim/closed_loop_simulation):
/// called at a fixed control rate with the time, the state and the model's kinematics, it
/// returns joint torques (and, for muscle-driven systems, excitations), held constant until the
/// next call (zero-order hold). C++ controllers derive from Controller; Python subclasses of
/// neuromech.Controller go through a pybind11 trampoline.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

struct ContactData;

/// What a controller sees at one control tick.
struct ControllerInput {
    double time = 0.0;             ///< [s]
    const Model* model = nullptr;  ///< the simulated model
    Data* data = nullptr;          ///< its kinematics at (q, u) (setState done); scratch allowed
    const Eigen::VectorXd* q = nullptr;    ///< generalized coordinates [nq]
    const Eigen::VectorXd* u = nullptr;    ///< generalized speeds [nu]
    const ContactData* contact = nullptr;  ///< contact outputs at (t, q, u), or null (no contact)
};

/// What a controller returns. Both vectors are sized by the simulation and zeroed before each
/// call; a controller fills what it drives.
struct ControllerOutput {
    /// Generalized forces added at the coordinates [nu] ([N m] rotational, [N] translational).
    Eigen::VectorXd tau;
    /// Muscle excitations in [0, 1] [num muscles]; empty for torque-driven systems (the
    /// extension point for muscle-driven dynamics).
    Eigen::VectorXd excitations;
};

/// A controller in the loop.
class Controller {
  public:
    virtual ~Controller() = default;
    /// Name used in results and error messages.
    virtual std::string name() const { return "controller"; }
    /// Called once before a run, with the model it will control.
    virtual void initialize(const Model& model) {}
    /// Computes the controls at one tick; must not keep references to `in` past the call.
    virtual void compute(const ControllerInput& in, ControllerOutput& out) = 0;
    /// Names of the internal signals the controller reports after each compute() (e.g. task
    /// positions and references); the closed loop records them as columns of these names.
    virtual std::vector<std::string> signalNames() const { return {}; }
    /// Writes those signals' values at the last compute() into out [signalNames().size()];
    /// must not allocate.
    virtual void signals(Eigen::Ref<Eigen::VectorXd> out) const {}
};

}  // namespace neuromech
