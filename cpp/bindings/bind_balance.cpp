// Bindings for the task-level balance controller (control/balance_controller, control/pid).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <limits>

#include "neuromech/control/allocated_controller.hpp"
#include "neuromech/control/balance_controller.hpp"
#include "neuromech/control/pid.hpp"
#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/optim/static_optimization_allocation.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

void bindBalance(py::module_& m) {
    py::class_<PidGains>(m, "PidGains", "One PID gain set (control/pid.hpp).")
        .def(py::init([](double kp, double ki, double kd, double limit) {
                 PidGains g{kp, ki, kd, limit};
                 checkPidGains(g);
                 return g;
             }),
             py::arg("kp") = 0.0, py::arg("ki") = 0.0, py::arg("kd") = 0.0,
             py::arg("integral_limit") = std::numeric_limits<double>::infinity())
        .def_readwrite("kp", &PidGains::kp, "[1/s^2]")
        .def_readwrite("ki", &PidGains::ki, "[1/s^3]")
        .def_readwrite("kd", &PidGains::kd, "[1/s]")
        .def_readwrite("integral_limit", &PidGains::integralLimit, "[unit s]");
    py::class_<Pid>(
        m, "Pid",
        "Vector PID with derivative on the measurement: a = kp e + ki I + kd (rdot - xdot).")
        .def(py::init<int, double, const PidGains&>(), py::arg("size"), py::arg("dt"),
             py::arg("gains"))
        .def(
            "step",
            [](Pid& p, const Eigen::VectorXd& r, const Eigen::VectorXd& rdot,
               const Eigen::VectorXd& x, const Eigen::VectorXd& xdot) {
                checkSize("Pid r", r.size(), p.size());
                checkSize("Pid rdot", rdot.size(), p.size());
                checkSize("Pid x", x.size(), p.size());
                checkSize("Pid xdot", xdot.size(), p.size());
                return Eigen::VectorXd(p.step(r, rdot, x, xdot));
            },
            py::arg("r"), py::arg("rdot"), py::arg("x"), py::arg("xdot"),
            "Output, then integrates the error.")
        .def("reset", &Pid::reset)
        .def_property_readonly("integral", &Pid::integral);

    py::class_<BalanceControllerSettings>(m, "BalanceControllerSettings",
                                          "Settings of BalanceController (indices, SI units).")
        .def(py::init<>())
        .def_readwrite("control_rate", &BalanceControllerSettings::controlRate)
        .def_readwrite("delay", &BalanceControllerSettings::delay)
        .def_readwrite("gains", &BalanceControllerSettings::gains)
        .def_readwrite("swing_body", &BalanceControllerSettings::swingBody)
        .def_readwrite("swing_station", &BalanceControllerSettings::swingStation)
        .def_readwrite("torso_body", &BalanceControllerSettings::torsoBody)
        .def_readwrite("torso_station", &BalanceControllerSettings::torsoStation)
        .def_readwrite("surrogate", &BalanceControllerSettings::surrogate,
                       "[6 x 6]: rows swing x, y, z, torso x, y, z; columns b0..b5")
        .def_readwrite("com_reference", &BalanceControllerSettings::comReference)
        .def_readwrite("com_follows_support", &BalanceControllerSettings::comFollowsSupport)
        .def_readwrite("com_follow_time", &BalanceControllerSettings::comFollowTime,
                       "[s] time constant of the CoM target following the support (0: at once)")
        .def_property(
            "support_points",
            [](const BalanceControllerSettings& s) {
                std::vector<std::pair<int, Eigen::Vector3d>> out;
                for (const auto& c : s.supportPoints) out.emplace_back(c.body, c.station);
                return out;
            },
            [](BalanceControllerSettings& s,
               const std::vector<std::pair<int, Eigen::Vector3d>>& pts) {
                s.supportPoints.clear();
                for (const auto& p : pts) s.supportPoints.push_back({p.first, p.second});
            },
            "(body index, station [m, body frame]) pairs")
        .def_readwrite("unactuated", &BalanceControllerSettings::unactuated)
        .def_readwrite("priority", &BalanceControllerSettings::priority)
        .def_readwrite("posture_reference", &BalanceControllerSettings::postureReference)
        .def_readwrite("posture_kp", &BalanceControllerSettings::postureKp)
        .def_readwrite("posture_kd", &BalanceControllerSettings::postureKd)
        .def_readwrite("torque_limit", &BalanceControllerSettings::torqueLimit)
        .def_readwrite("capture_point_gain", &BalanceControllerSettings::capturePointGain,
                       "> 0: the horizontal CoM follows the capture-point law of this gain")
        .def_readwrite("capture_point_cop_margin",
                       &BalanceControllerSettings::capturePointCopMargin,
                       "[m] the law's CoP kept this far inside the support points' box at the "
                       "heel (-x)")
        .def_readwrite("capture_point_toe_margin",
                       &BalanceControllerSettings::capturePointToeMargin,
                       "[m] the law's CoP margin at the toes (the box's +x side)")
        .def_readwrite("capture_point_lateral_margin",
                       &BalanceControllerSettings::capturePointLateralMargin,
                       "[m] the law's CoP margin on both sides across the foot (z)")
        .def_readwrite("capture_point_lateral", &BalanceControllerSettings::capturePointLateral,
                       "the law also along ground z")
        .def_readwrite("support_limits", &BalanceControllerSettings::supportLimits,
                       "unilateral friction limits on the support points (SupportWrenchLimits)")
        .def_readwrite("support_friction", &BalanceControllerSettings::supportFriction,
                       "pyramid friction coefficient of the support points")
        .def_readwrite("support_damping", &BalanceControllerSettings::supportDamping,
                       "[1/s] damping >= 0 of the support foot's rotation about ground x, y, z "
                       "in the support-consistent constraint (3,)")
        .def_readwrite("support_min_load", &BalanceControllerSettings::supportMinLoad,
                       "[N] least normal force of each support point under the limits")
        .def_readwrite("support_limit_weights", &BalanceControllerSettings::supportLimitWeights,
                       "4 weights of the task errors under the limits: priority ranks highest "
                       "first, then the posture task");

    py::class_<TorqueAllocation, std::shared_ptr<TorqueAllocation>>(
        m, "TorqueAllocation",
        "The last stage of BalanceController (desired torques -> actuators).");
    py::class_<AllocatedController, Controller, std::shared_ptr<AllocatedController>>(
        m, "AllocatedController",
        "A torque controller followed by an allocation: its torques are the allocation's "
        "desired torques; outputs excitations (muscle-driven) or the allocated torques.")
        .def(py::init<std::shared_ptr<Controller>, std::shared_ptr<TorqueAllocation>>(),
             py::arg("inner"), py::arg("allocation"), py::keep_alive<1, 2>(),
             py::keep_alive<1, 3>())
        .def_property_readonly("desired_torque", &AllocatedController::desiredTorque);
    // A read-only vector property as a NumPy copy of what the getter returns.
    auto copied = [](auto getter) {
        return [getter](const StaticOptimizationAllocation& a) {
            return Eigen::VectorXd((a.*getter)());
        };
    };
    py::class_<StaticOptimizationAllocation, TorqueAllocation,
               std::shared_ptr<StaticOptimizationAllocation>>(
        m, "StaticOptimizationAllocation",
        "Static optimization at each control step: desired torques -> muscle activations "
        "(rigid tendon) + reserves; the muscles' torques replace the joint torques.")
        .def(py::init([](const PyModel& pm, const PathSet& paths, std::vector<int> rows,
                         Eigen::VectorXd fmax, py::object muscles, std::vector<int> muscleIndices,
                         std::vector<int> reserves, double reserveForce, bool passive) {
                 std::optional<InextensibleTendonForce> phys;
                 std::optional<MuscleSet> forward;
                 if (!muscles.is_none()) {
                     const MuscleSet& ms = muscles.cast<const MuscleSet&>();
                     std::vector<MuscleSpec> specs;
                     for (int i : muscleIndices) {
                         if (i < 0 || i >= ms.size())
                             throw py::index_error("muscle index " + std::to_string(i) +
                                                   " outside [0, " + std::to_string(ms.size()) +
                                                   ")");
                         specs.push_back(ms.spec(i));
                     }
                     phys.emplace(specs);
                     if (passive) {
                         for (MuscleSpec& s : specs) s.ignoreTendonCompliance = true;
                         forward.emplace(specs);
                     }
                 } else if (passive) {
                     throw py::value_error("passive=True needs muscles (a MuscleSet)");
                 }
                 return std::make_shared<StaticOptimizationAllocation>(
                     pm.model, paths, std::move(rows), std::move(fmax), std::move(phys),
                     std::move(reserves), reserveForce, std::move(forward));
             }),
             py::arg("model"), py::arg("paths"), py::arg("path_rows"),
             py::arg("max_isometric_force"), py::arg("muscles"), py::arg("muscle_indices"),
             py::arg("reserve_coordinates"), py::arg("reserve_optimal_force") = 1.0,
             py::arg("passive") = false,
             "muscles: a MuscleSet for rigid-tendon physiology (None: maximum isometric force); "
             "muscle_indices: its index of each path row's muscle; passive: count the muscles' "
             "forces at activation 0 (rigid tendons: passive + minimum activation) at the "
             "current state as known, activations in [0, 1 - minimum activation] on top of it "
             "(a muscle-driven loop with rigid tendons).")
        .def("set_activation_lead", &StaticOptimizationAllocation::setActivationLead,
             py::arg("lead"),
             "Muscle-driven with activation dynamics (needs passive=True): excitations that move "
             "the activations toward the optimal ones at the rate (a* - a) / lead [s] (computed "
             "muscle control's law), a being the allocation's own estimate from its held "
             "excitations; 0: excitations = a*.")
        .def_property("forward_forces", &StaticOptimizationAllocation::forwardForces,
                      &StaticOptimizationAllocation::setForwardForces,
                      "With passive=True: each step's muscle forces are the forward "
                      "(rigid-tendon) muscles' own, linearized at the last step's activations "
                      "(their tangent), so that a muscle-driven plant makes the optimized force "
                      "although Thelen 2003's force-velocity relation depends on activation "
                      "(False, default: OpenSim's force at full activation per unit "
                      "activation).")
        .def("set_initial_activations", &StaticOptimizationAllocation::setInitialActivations,
             py::arg("activations"),
             "Where the activation estimate starts (the simulation's initial activations, "
             "allocation order); empty: default_activation.")
        .def_property_readonly("activation_estimate",
                               copied(&StaticOptimizationAllocation::activationEstimate))
        .def_property_readonly("passive_torque",
                               copied(&StaticOptimizationAllocation::passiveTorque))
        .def_property_readonly("activations", copied(&StaticOptimizationAllocation::activations))
        .def_property_readonly("reserve_torques",
                               copied(&StaticOptimizationAllocation::reserveTorques))
        .def_property_readonly("steps", &StaticOptimizationAllocation::steps)
        .def_property_readonly("failures", &StaticOptimizationAllocation::failures)
        .def_property_readonly("max_reserve", &StaticOptimizationAllocation::maxReserve)
        .def_property_readonly("max_residual", &StaticOptimizationAllocation::maxResidual)
        .def_property_readonly("first_failure_time",
                               &StaticOptimizationAllocation::firstFailureTime,
                               "Time [s] of the first step whose QP was not optimal (NaN: none).")
        .def_property_readonly("first_failure_status",
                               &StaticOptimizationAllocation::firstFailureStatus,
                               "That step's QP status (QPStatus.optimal: none failed).");

    py::class_<BalanceController, Controller, std::shared_ptr<BalanceController>>(
        m, "BalanceController",
        "Task-level balance controller (Mansouri et al. 2017): surrogate references, PID task "
        "control, 60 ms delay, support-consistent prioritized operational-space torques.")
        .def(py::init([](const PyModel& pm, const BalanceControllerSettings& s,
                         std::shared_ptr<TorqueAllocation> allocation) {
                 return std::make_shared<BalanceController>(pm.model, s, std::move(allocation));
             }),
             py::arg("model"), py::arg("settings"), py::arg("allocation") = nullptr)
        .def_property(
            "priority", [](const BalanceController& c) { return c.settings().priority; },
            &BalanceController::setPriorityOrder)
        .def("reset", &BalanceController::reset)
        .def_property_readonly(
            "settings", [](const BalanceController& c) { return c.settings(); },
            "a copy of the settings the controller was made with")
        .def("evaluate_surrogate",
             [](const BalanceController& c, double X, double Y) {
                 return Eigen::VectorXd(c.evaluateSurrogate(X, Y));
             })
        .def_property_readonly("control_rate",
                               [](const BalanceController& c) { return c.settings().controlRate; })
        .def_property_readonly("delay_samples", &BalanceController::delaySamples)
        .def_property_readonly(
            "cop_demand", [](const BalanceController& c) { return Eigen::Vector2d(c.copDemand()); },
            "(x, z) [m, ground] of the last tick's demanded centre of pressure (NaN: no push)")
        .def_property_readonly("cop_margin", &BalanceController::copMargin,
                               "[m] its distance inside the support's bounding box (< 0: outside)")
        .def_property_readonly("support_limited", &BalanceController::supportLimited,
                               "whether the support limits changed the last tick's solution")
        .def_property_readonly("references", &BalanceController::references)
        .def_property_readonly("task_positions", &BalanceController::taskPositions)
        .def_property_readonly("commanded_accelerations",
                               &BalanceController::commandedAccelerations)
        .def_property_readonly("applied_accelerations", &BalanceController::appliedAccelerations)
        .def_property_readonly("desired_torque", &BalanceController::desiredTorque)
        .def_property_readonly("stage_times", [](const BalanceController& c) {
            const auto& t = c.stageTimes();
            py::dict d;
            d["references"] = t.references;
            d["pid"] = t.pid;
            d["operational_space"] = t.operationalSpace;
            d["allocation"] = t.allocation;
            d["calls"] = t.calls;
            return d;
        });
}
