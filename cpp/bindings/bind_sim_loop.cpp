// Bindings for the closed loop: Controller (subclassable from Python), JointPDController,
// DelayLine and ClosedLoopSimulation (sim/closed_loop_simulation).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "muscle_options.hpp"
#include "neuromech/contact/body_load.hpp"
#include "neuromech/control/controller.hpp"
#include "neuromech/control/delay_line.hpp"
#include "neuromech/control/joint_pd_controller.hpp"
#include "neuromech/sim/closed_loop_simulation.hpp"
#include "neuromech/sim/muscle_driven_closed_loop.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

namespace {

using Vec = Eigen::VectorXd;

// Python subclasses override compute(self, t, q, u) -> tau (array of nu), or -> (tau,
// excitations) for a muscle-driven simulation, and optionally name(self). Calls happen with the
// GIL held.
class PyController : public Controller {
  public:
    std::string name() const override {
        py::gil_scoped_acquire gil;
        py::function f = py::get_override(static_cast<const Controller*>(this), "name");
        if (f) return f().cast<std::string>();
        return py::type::of(py::cast(this)).attr("__name__").cast<std::string>();
    }
    void compute(const ControllerInput& in, ControllerOutput& out) override {
        py::gil_scoped_acquire gil;
        py::function f = py::get_override(static_cast<const Controller*>(this), "compute");
        if (!f) fail("controller '", name(), "' does not define compute(self, t, q, u)");
        py::object r = f(in.time, *in.q, *in.u);
        py::object torques = r;
        if (py::isinstance<py::tuple>(r)) {
            py::tuple pair = r.cast<py::tuple>();
            if (pair.size() != 2)
                fail("compute() returned a tuple of ", pair.size(),
                     " items; expected (tau, excitations)");
            torques = pair[0];
            const Vec e = pair[1].cast<Vec>();
            if (e.size() != out.excitations.size())
                fail("compute() returned ", e.size(), " excitations; the simulation drives ",
                     out.excitations.size(), " muscles");
            out.excitations = e;
        }
        const Vec tau = torques.cast<Vec>();
        if (tau.size() != out.tau.size())
            fail("compute() returned ", tau.size(), " torques; the model has ", out.tau.size(),
                 " coordinates");
        out.tau = tau;
    }
};

}  // namespace

void bindSimLoop(py::module_& m) {
    py::class_<Controller, PyController, std::shared_ptr<Controller>>(
        m, "Controller",
        "A controller in the closed loop. Subclass it in Python and define compute(self, t, q, u) "
        "returning joint torques [nu], or (torques [nu], excitations [muscles]) in a "
        "muscle-driven simulation (held until the next control tick); name(self) optional.")
        .def(py::init<>())
        .def("name", &Controller::name);
    py::class_<JointPDController, Controller, std::shared_ptr<JointPDController>>(
        m, "JointPDController",
        "tau = kp (q_ref - q) - kd u per coordinate (zero gains: unactuated).")
        .def(py::init<Vec, Vec, Vec, std::string>(), py::arg("q_ref"), py::arg("kp"), py::arg("kd"),
             py::arg("name") = "joint_pd")
        .def_property_readonly("q_ref", &JointPDController::qRef)
        .def_property_readonly("kp", &JointPDController::kp)
        .def_property_readonly("kd", &JointPDController::kd);
    py::class_<DelayLine>(m, "DelayLine", "Delays a vector signal by exactly N control periods.")
        .def(py::init<int, int, const Vec&>(), py::arg("size"), py::arg("delay_samples"),
             py::arg("initial") = Vec())
        .def_static("from_duration", &DelayLine::fromDuration, py::arg("size"), py::arg("delay"),
                    py::arg("rate"), py::arg("initial") = Vec(),
                    "A delay of `delay` s at `rate` Hz (must be a whole number of periods).")
        .def(
            "push", [](DelayLine& d, const Vec& x) { return Vec(d.push(x)); }, py::arg("x"),
            "Puts in this period's sample; returns the one from N periods before.")
        .def("reset", &DelayLine::reset, py::arg("initial") = Vec())
        .def_property_readonly("delay_samples", &DelayLine::delaySamples)
        .def_property_readonly("size", &DelayLine::size);

    py::class_<ClosedLoopSettings>(m, "ClosedLoopSettings", "Settings of a closed-loop run.")
        .def(py::init<>())
        .def_readwrite("duration", &ClosedLoopSettings::duration)
        .def_readwrite("control_rate", &ClosedLoopSettings::controlRate)
        .def_readwrite("record_every", &ClosedLoopSettings::recordEvery)
        .def_property(
            "accuracy", [](const ClosedLoopSettings& s) { return s.integrator.accuracy; },
            [](ClosedLoopSettings& s, double v) { s.integrator.accuracy = v; })
        .def_property(
            "absolute_tolerance",
            [](const ClosedLoopSettings& s) { return s.integrator.absoluteTolerance; },
            [](ClosedLoopSettings& s, double v) { s.integrator.absoluteTolerance = v; })
        .def_property(
            "max_step", [](const ClosedLoopSettings& s) { return s.integrator.maxStep; },
            [](ClosedLoopSettings& s, double v) { s.integrator.maxStep = v; })
        .def_property(
            "max_steps_per_tick", [](const ClosedLoopSettings& s) { return s.integrator.maxSteps; },
            [](ClosedLoopSettings& s, long v) {
                if (v < 1) fail("ClosedLoopSettings.max_steps_per_tick: expected >= 1, got ", v);
                s.integrator.maxSteps = v;
            },
            "integrator steps (accepted + rejected) allowed per control tick; beyond them the "
            "run ends with status integration_failed")
        .def_property(
            "integrator",
            [](const ClosedLoopSettings& s) { return integrationMethodName(s.method); },
            [](ClosedLoopSettings& s, const std::string& v) {
                if (v == "dormand_prince45")
                    s.method = IntegrationMethod::DormandPrince45;
                else if (v == "rosenbrock2")
                    s.method = IntegrationMethod::Rosenbrock2;
                else
                    fail(
                        "ClosedLoopSettings.integrator: expected 'dormand_prince45' or "
                        "'rosenbrock2', got '",
                        v, "'");
            },
            "'dormand_prince45' (explicit, error-controlled) or 'rosenbrock2' (linearly "
            "implicit in the contact forces: steps not limited by contact stiffness)")
        .def_readwrite("fall_body", &ClosedLoopSettings::fallBody)
        .def_readwrite("fall_height", &ClosedLoopSettings::fallHeight)
        .def_readwrite("fall_contact_group", &ClosedLoopSettings::fallContactGroup,
                       "stop with 'fell' when this contact group carries no load for "
                       "fall_contact_time s; '' disables")
        .def_readwrite("fall_contact_time", &ClosedLoopSettings::fallContactTime);
    py::class_<ClosedLoopResult>(m, "ClosedLoopResult", "Recorded columns and how the run ended.")
        .def_property_readonly(
            "status", [](const ClosedLoopResult& r) { return simulationStatusName(r.status); })
        .def_readonly("message", &ClosedLoopResult::message)
        .def_readonly("end_time", &ClosedLoopResult::endTime)
        .def_readonly("columns", &ClosedLoopResult::columns)
        .def_readonly("values", &ClosedLoopResult::values)
        .def_readonly("final_q", &ClosedLoopResult::finalQ)
        .def_readonly("final_u", &ClosedLoopResult::finalU)
        .def_readonly("final_state", &ClosedLoopResult::finalState,
                      "the whole system state at end_time")
        .def_readonly("steps", &ClosedLoopResult::steps)
        .def_readonly("rejected", &ClosedLoopResult::rejected)
        .def_readonly("evaluations", &ClosedLoopResult::evaluations);
    py::class_<BodyLoad, std::shared_ptr<BodyLoad>>(m, "BodyLoad",
                                                    "A load applied to bodies during simulation.")
        .def("name", &BodyLoad::name);
    py::class_<PointTrackingSpringDamper, BodyLoad, std::shared_ptr<PointTrackingSpringDamper>>(
        m, "PointTrackingSpringDamper",
        "F = k (r(t) - p) + c (r'(t) - v_p) on a body point p, r(t) a cubic spline through "
        "samples.")
        .def(py::init([](const PyModel& pm, std::string name, const std::string& body,
                         const Eigen::Vector3d& point, double k, double c, const Vec& times,
                         const Eigen::MatrixXd& positions) {
                 return std::make_shared<PointTrackingSpringDamper>(pm.M(), std::move(name), body,
                                                                    point, k, c, times, positions);
             }),
             py::arg("model"), py::arg("name"), py::arg("body"), py::arg("point"),
             py::arg("stiffness"), py::arg("damping"), py::arg("times"), py::arg("positions"))
        .def(
            "reference",
            [](const PointTrackingSpringDamper& s, double t) {
                Eigen::Vector3d p, v;
                s.calcReference(t, p, v);
                return py::make_tuple(Vec(p), Vec(v));
            },
            py::arg("t"), "(position, velocity) of the reference at time t.");
    py::class_<ClosedLoopSimulation>(
        m, "ClosedLoopSimulation",
        "Forward simulation with contact and a controller at a fixed rate.")
        .def(py::init([](const PyModel& pm, std::shared_ptr<ContactSet> contact,
                         std::shared_ptr<Controller> controller) {
                 return new ClosedLoopSimulation(
                     pm.model, std::shared_ptr<const ContactSet>(contact), std::move(controller));
             }),
             py::arg("model"), py::arg("contact") = nullptr, py::arg("controller") = nullptr,
             py::keep_alive<1, 4>())
        .def(
            "add_load",
            [](ClosedLoopSimulation& sim, std::shared_ptr<BodyLoad> l) {
                sim.addLoad(std::move(l));
            },
            py::arg("load"), py::keep_alive<1, 2>(), "Adds a BodyLoad applied at every evaluation.")
        .def(
            "add_external_loads",
            [](ClosedLoopSimulation& sim, const ExternalLoadsSpec& spec,
               const TimeSeriesTable& data) {
                auto loads = std::make_shared<const ExternalLoads>(sim.model(), spec, data);
                sim.addLoad(std::make_shared<ExternalLoadsBodyLoad>(loads, spec.name));
            },
            py::arg("spec"), py::arg("data"),
            "Applies measured ExternalLoads (force plates) during the run.")
        .def("run", &ClosedLoopSimulation::run, py::arg("q0"), py::arg("u0"), py::arg("settings"),
             py::call_guard<py::gil_scoped_release>(),
             "Runs from (q0, u0) at t = 0; returns a ClosedLoopResult (status, columns, values).")
        .def("run_from", &ClosedLoopSimulation::runFrom, py::arg("y0"), py::arg("settings"),
             py::call_guard<py::gil_scoped_release>(),
             "Runs from the whole system state y0 [state_size] at t = 0.")
        .def_property_readonly("state_size", &ClosedLoopSimulation::stateSize)
        .def_property_readonly("state_names", &ClosedLoopSimulation::stateNames)
        .def_property_readonly("excitation_names", &ClosedLoopSimulation::excitationNames);
    py::class_<MuscleDrivenClosedLoop, ClosedLoopSimulation>(
        m, "MuscleDrivenClosedLoop",
        "The closed loop on the model's muscles: the controller's excitations drive activation "
        "dynamics and fiber states (state [q, u, activations, fiber lengths]); its torques are "
        "added (reserves); contact and loads as ClosedLoopSimulation.")
        .def(py::init([](const PyModel& pm, std::shared_ptr<ContactSet> contact,
                         std::shared_ptr<Controller> controller, bool rigidTendon,
                         bool activationDynamics) {
                 return new MuscleDrivenClosedLoop(
                     std::make_shared<const MuscleDrivenModel>(
                         pm.model, py_bindings::musclesWithOptions(*pm.model, rigidTendon,
                                                                   activationDynamics)),
                     std::shared_ptr<const ContactSet>(contact), std::move(controller));
             }),
             py::arg("model"), py::arg("contact") = nullptr, py::arg("controller") = nullptr,
             py::arg("rigid_tendon") = false, py::arg("activation_dynamics") = true,
             py::keep_alive<1, 4>(),
             "rigid_tendon: every muscle with an inextensible tendon (no fiber state; OpenSim's "
             "ignore_tendon_compliance); activation_dynamics=False: every muscle's activation is "
             "its excitation (ignore_activation_dynamics). Defaults: as the model file says.")
        .def(
            "initial_state",
            [](MuscleDrivenClosedLoop& sim, const Vec& q0, const Vec& u0, const Vec& a) {
                return sim.initialState(q0, u0, a);
            },
            py::arg("q0"), py::arg("u0"), py::arg("activations") = Vec(),
            "The state at (q0, u0) with these activations (empty: default_activation) and the "
            "fibers at equilibrium.")
        .def_property_readonly(
            "muscle_names",
            [](const MuscleDrivenClosedLoop& sim) { return sim.muscleModel().muscles().names(); })
        .def_property_readonly("locked_coordinates", [](const MuscleDrivenClosedLoop& sim) {
            return sim.muscleModel().lockedCoordinates();
        });
}
