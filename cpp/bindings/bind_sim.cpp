// Bindings for sim/ (integrator settings, SimulationError, muscle-driven forward dynamics and the
// open-loop forward simulation) and io/controls (OpenSim ControlSet files).
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "muscle_options.hpp"
#include "neuromech/io/controls.hpp"
#include "neuromech/sim/forward_simulation.hpp"
#include "neuromech/sim/integrator.hpp"
#include "neuromech/sim/muscle_driven_dynamics.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

namespace {

// A MuscleDrivenModel plus one workspace for convenience calls from Python.
struct PyMuscleDriven {
    std::shared_ptr<const MuscleDrivenModel> model;
    std::unique_ptr<MuscleDrivenData> ws;
    explicit PyMuscleDriven(std::shared_ptr<const MuscleDrivenModel> m)
        : model(std::move(m)), ws(std::make_unique<MuscleDrivenData>(*model)) {}
    const MuscleDrivenModel& M() const { return *model; }
};

py::dict statsDict(const IntegratorStats& s) {
    py::dict d;
    d["accepted"] = s.accepted;
    d["rejected"] = s.rejected;
    d["evaluations"] = s.evaluations;
    d["last_step"] = s.lastStep;
    return d;
}

}  // namespace

void bindSim(py::module_& m) {
    // SimulationError -> neuromech.SimulationError (a RuntimeError) with .time, .index, .quantity.
    static py::exception<SimulationError> simError(m, "SimulationError", PyExc_RuntimeError);
    simError.doc() =
        "The integration failed or blew up: .time [s], .index (state component or -1), "
        ".quantity (its name).";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const SimulationError& e) {
            py::object err = py::reinterpret_borrow<py::object>(simError.ptr())(e.what());
            err.attr("time") = e.time();
            err.attr("index") = e.index();
            err.attr("quantity") = e.quantity();
            PyErr_SetObject(simError.ptr(), err.ptr());
        }
    });

    py::class_<IntegratorSettings>(m, "IntegratorSettings",
                                   "Accuracy and limits of the Dormand-Prince 5(4) integration.")
        .def(py::init<>())
        .def_readwrite("accuracy", &IntegratorSettings::accuracy,
                       "relative tolerance per component")
        .def_readwrite("absolute_tolerance", &IntegratorSettings::absoluteTolerance)
        .def_readwrite("initial_step", &IntegratorSettings::initialStep, "[s]")
        .def_readwrite("min_step", &IntegratorSettings::minStep, "[s]")
        .def_readwrite("max_step", &IntegratorSettings::maxStep, "[s]")
        .def_readwrite("max_steps", &IntegratorSettings::maxSteps, "accepted + rejected steps")
        .def_readwrite("blowup_threshold", &IntegratorSettings::blowupThreshold,
                       "|x_i| above this is a blow-up");

    py::class_<ControlLinearSpec>(m, "ControlLinear",
                                  "One OpenSim ControlLinear (value nodes of one control).")
        .def(py::init<>())
        .def_readwrite("name", &ControlLinearSpec::name)
        .def_readwrite("extrapolate", &ControlLinearSpec::extrapolate)
        .def_readwrite("use_steps", &ControlLinearSpec::useSteps)
        .def_readwrite("is_model_control", &ControlLinearSpec::isModelControl)
        .def_readwrite("default_min", &ControlLinearSpec::defaultMin)
        .def_readwrite("default_max", &ControlLinearSpec::defaultMax)
        .def_readwrite("times", &ControlLinearSpec::times, "node times [s]")
        .def_readwrite("values", &ControlLinearSpec::values, "node values")
        .def_readonly("line", &ControlLinearSpec::line)
        .def(
            "value", [](const ControlLinearSpec& c, double t) { return calcControlValue(c, t); },
            py::arg("t"), "The value at t [s] as OpenSim's ControlLinear::getControlValue.");
    py::class_<ControlSetSpec>(m, "ControlSet", "An OpenSim ControlSet (controls .xml).")
        .def(py::init<>())
        .def_readwrite("name", &ControlSetSpec::name)
        .def_readwrite("source_file", &ControlSetSpec::sourceFile)
        .def_readwrite("controls", &ControlSetSpec::controls);
    m.def("read_controls", &readControls, py::arg("path"),
          "Reads an OpenSim ControlSet .xml (ControlLinear value nodes). Raises ValueError naming "
          "the "
          "file, line and control.");
    m.def("read_controls_string", &readControlsString, py::arg("xml"),
          py::arg("source_name") = "<string>");

    py::class_<PyMuscleDriven>(
        m, "MuscleDrivenModel",
        "A model with its muscles compiled for forward dynamics. State x = (q, u, "
        "activations, fiber states); controls = one excitation per muscle.")
        .def(
            py::init([](const PyModel& pm, bool rigidTendon, bool activationDynamics) {
                py::gil_scoped_release r;
                return new PyMuscleDriven(std::make_shared<const MuscleDrivenModel>(
                    pm.model,
                    py_bindings::musclesWithOptions(*pm.model, rigidTendon, activationDynamics)));
            }),
            py::arg("model"), py::arg("rigid_tendon") = false,
            py::arg("activation_dynamics") = true,
            "rigid_tendon: every muscle with an inextensible tendon (ignore_tendon_compliance); "
            "activation_dynamics=False: activation = excitation (ignore_activation_dynamics; for "
            "Thelen2003Muscle an extension: OpenSim rejects it). Defaults: as the model file says.")
        .def_property_readonly("num_states",
                               [](const PyMuscleDriven& p) { return p.M().numStates(); })
        .def_property_readonly("num_muscles",
                               [](const PyMuscleDriven& p) { return p.M().numMuscles(); })
        .def_property_readonly("nq", [](const PyMuscleDriven& p) { return p.M().nq(); })
        .def_property_readonly("nu", [](const PyMuscleDriven& p) { return p.M().nu(); })
        .def_property_readonly("muscle_names",
                               [](const PyMuscleDriven& p) { return p.M().muscles().names(); })
        .def_property_readonly(
            "state_names", [](const PyMuscleDriven& p) { return p.M().stateNames(); },
            "OpenSim 4.x state names in x order.")
        .def_property_readonly(
            "legacy_state_names", [](const PyMuscleDriven& p) { return p.M().legacyStateNames(); },
            "OpenSim 3.x state names in x order.")
        .def(
            "activation_index",
            [](const PyMuscleDriven& p, int i) { return p.M().activationIndex(i); },
            py::arg("muscle"), "Index in x of the muscle's activation, or -1.")
        .def(
            "fiber_state_index",
            [](const PyMuscleDriven& p, int i) { return p.M().fiberStateIndex(i); },
            py::arg("muscle"), "Index in x of the muscle's fiber state, or -1 (rigid tendon).")
        .def("default_state", [](const PyMuscleDriven& p) { return p.M().defaultState(); })
        .def(
            "derivative",
            [](PyMuscleDriven& p, double t, const Eigen::VectorXd& x, const Eigen::VectorXd& e) {
                Eigen::VectorXd xdot(p.M().numStates());
                computeMuscleDrivenDerivative(p.M(), *p.ws, t, x, e, xdot);
                return xdot;
            },
            py::arg("t"), py::arg("x"), py::arg("excitations"),
            "xdot = f(t, x, e) [num_states]; leaves the muscles' quantities for lengths(), "
            "tensions(), ...")
        .def(
            "compute_muscles",
            [](PyMuscleDriven& p, const Eigen::VectorXd& x, const Eigen::VectorXd& e) {
                Eigen::VectorXd xdot = Eigen::VectorXd::Zero(p.M().numStates());
                computeMuscleTensions(p.M(), *p.ws, 0.0, x, e, xdot);
                return p.ws->tensions;
            },
            py::arg("x"), py::arg("excitations"),
            "The muscles at x (lengths, moment arms, states, tendon forces; no multibody "
            "dynamics); "
            "returns the tendon forces [N] and leaves the rest for lengths(), moment_arms(), ...")
        .def(
            "equilibrate",
            [](PyMuscleDriven& p, Eigen::VectorXd x, const Eigen::VectorXd& e) {
                equilibrateMuscles(p.M(), *p.ws, x, e);
                return x;
            },
            py::arg("x"), py::arg("excitations"),
            "x with its fiber states at the fiber-tendon equilibrium (OpenSim's "
            "equilibrateMuscles).")
        .def(
            "lengths", [](const PyMuscleDriven& p) { return p.ws->lengths; },
            "MTU lengths [m] at the last derivative().")
        .def(
            "speeds", [](const PyMuscleDriven& p) { return p.ws->speeds; },
            "MTU lengthening speeds [m/s] at the last derivative().")
        .def(
            "moment_arms", [](const PyMuscleDriven& p) { return p.ws->momentArms; },
            "Moment arms R [muscles x nu] at the last derivative().")
        .def(
            "tensions", [](const PyMuscleDriven& p) { return p.ws->tensions; },
            "Tendon forces [N] at the last derivative().")
        .def(
            "activations", [](const PyMuscleDriven& p) { return p.ws->activations; },
            "Activations the muscles used at the last derivative().")
        .def(
            "muscle_generalized_forces",
            [](const PyMuscleDriven& p) { return p.ws->muscleGeneralizedForces; },
            "R^T F_T [nu] at the last derivative().")
        .def(
            "initial_state",
            [](const PyMuscleDriven& p, const TimeSeriesTable& table, double t0,
               bool allowMissing) {
                std::vector<std::string> defaulted;
                Eigen::VectorXd x =
                    initialStateFromTable(p.M(), table, t0, allowMissing, &defaulted);
                return py::make_tuple(x, defaulted);
            },
            py::arg("table"), py::arg("t0") = 0.0, py::arg("allow_missing") = false,
            "(x0, defaulted state names) from an OpenSim states table, as ForwardTool.")
        .def(
            "uncontrolled_muscles",
            [](const PyMuscleDriven& p, const ControlSetSpec& cs) {
                return ControlSetExcitations(p.M(), cs).uncontrolledMuscles();
            },
            py::arg("controls"), "Muscles no control of the set drives (checks the names).")
        .def(
            "simulate",
            [](const PyMuscleDriven& p, const py::object& controls, double t0,
               const Eigen::VectorXd& x0, const std::vector<double>& reportTimes,
               const IntegratorSettings& settings) {
                ForwardResult r;
                if (py::isinstance<ControlSetSpec>(controls)) {
                    const ControlSetExcitations ex(p.M(), controls.cast<const ControlSetSpec&>());
                    const ExcitationFunction f = ex.function();
                    py::gil_scoped_release release;
                    r = simulateForward(p.M(), f, t0, x0, reportTimes, settings);
                } else {
                    // A Python callable e(t) -> array [num_muscles].
                    const int nm = p.M().numMuscles();
                    py::function fn = controls.cast<py::function>();
                    const ExcitationFunction f = [fn, nm](double t, Eigen::Ref<Eigen::VectorXd> e) {
                        const Eigen::VectorXd v = fn(t).cast<Eigen::VectorXd>();
                        checkSize("excitations returned by the controls function", v.size(), nm);
                        e = v;
                    };
                    r = simulateForward(p.M(), f, t0, x0, reportTimes, settings);
                }
                return py::make_tuple(r.states, statsDict(r.stats));
            },
            py::arg("controls"), py::arg("t0"), py::arg("x0"), py::arg("report_times"),
            py::arg("settings") = IntegratorSettings{},
            "Integrates from (t0, x0) driven by a ControlSet or a callable e(t); returns "
            "(TimeSeriesTable "
            "of the states at report_times, integrator stats). Raises SimulationError on failure.");

    m.def("uniform_report_times", &uniformReportTimes, py::arg("t0"), py::arg("t_final"),
          py::arg("dt"),
          "t0, t0 + dt, ..., t_final. Raises ValueError unless t_final > t0 and dt > 0.");
}
