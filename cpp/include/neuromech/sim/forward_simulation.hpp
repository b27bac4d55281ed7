#pragma once
/// @file forward_simulation.hpp
/// Open-loop forward simulation of a muscle-driven model, as OpenSim's ForwardTool runs it:
/// excitations as functions of time (e.g. a ControlSet file, ControlSetController), the initial
/// state from a states .sto, Dormand-Prince integration of computeMuscleDrivenDerivative, and
/// the states recorded at requested times.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "neuromech/io/controls.hpp"
#include "neuromech/io/table.hpp"
#include "neuromech/sim/integrator.hpp"
#include "neuromech/sim/muscle_driven_dynamics.hpp"

namespace neuromech {

/// Writes the excitation of every muscle at time t [s] into `excitations` [nm] (already sized).
using ExcitationFunction = std::function<void(double t, Eigen::Ref<Eigen::VectorXd> excitations)>;

/// A ControlSet resolved against a model's muscles, as OpenSim's ControlSetController does: the
/// control named "<muscle>" or "<muscle>.excitation" drives that muscle; muscles without a
/// control get excitation 0 (OpenSim's default control).
class ControlSetExcitations {
  public:
    /// Throws std::invalid_argument naming the file, line and control when a control names no
    /// muscle of the model (or an actuator that is not a muscle: only muscles are simulated).
    ControlSetExcitations(const MuscleDrivenModel& model, const ControlSetSpec& controls);
    /// Excitations at t [nm] (calcControlValue of each muscle's control).
    void evaluate(double t, Eigen::Ref<Eigen::VectorXd> excitations) const;
    /// Names of the muscles no control drives (excitation 0).
    const std::vector<std::string>& uncontrolledMuscles() const { return uncontrolled_; }
    /// As an ExcitationFunction (keeps a copy of this object).
    ExcitationFunction function() const;

  private:
    std::vector<ControlLinearSpec> controls_;  // by muscle; empty times = uncontrolled
    std::vector<std::string> uncontrolled_;
};

/// The initial state x0 from an OpenSim states table (ForwardTool's states_file): the row at
/// the latest time <= t0 (no interpolation, as ForwardTool). Columns are matched by the 4.x
/// state names (/jointset/J/C/value, /jointset/J/C/speed, /forceset/M/activation,
/// /forceset/M/fiber_length), any label ending in their tail (/C/value, /M/activation), or the
/// 3.x names (C, C_u, M.activation, M.fiber_length). Rotational values are converted from
/// degrees only when the header says inDegrees=yes (metadata), never by readStorage's guess for
/// headers without version and inDegrees. A state with no column is an error (std::invalid_argument
/// naming it and the file) unless `allowMissing`, which keeps the model's default value and lists
/// it in `defaulted`.
Eigen::VectorXd initialStateFromTable(const MuscleDrivenModel& model, const TimeSeriesTable& states,
                                      double t0, bool allowMissing = false,
                                      std::vector<std::string>* defaulted = nullptr);

/// The result of a forward simulation.
struct ForwardResult {
    /// States at the report times, labels = MuscleDrivenModel::stateNames() (radians, m, m/s).
    TimeSeriesTable states;
    IntegratorStats stats;
};

/// Integrates x' = computeMuscleDrivenDerivative(t, x, excitations(t)) from (t0, x0) through
/// `reportTimes` (strictly increasing, >= t0; the state at each is recorded). Throws
/// std::invalid_argument for bad inputs (sizes, report times) and SimulationError (time, state
/// index and name) when the integration fails or blows up (NaN, |x_i| > blowupThreshold).
ForwardResult simulateForward(const MuscleDrivenModel& model, const ExcitationFunction& excitations,
                              double t0, const Eigen::VectorXd& x0,
                              const std::vector<double>& reportTimes,
                              const IntegratorSettings& settings = {},
                              const AppliedForceFunction* applied = nullptr);

/// Report times t0, t0 + dt, ..., and tFinal (the last interval may be shorter). Throws
/// std::invalid_argument unless tFinal > t0 and dt > 0 (finite).
std::vector<double> uniformReportTimes(double t0, double tFinal, double dt);

}  // namespace neuromech
