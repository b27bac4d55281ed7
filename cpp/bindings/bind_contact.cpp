// Bindings for contact/: measured external loads (and, later, contact models).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "neuromech/contact/external_loads.hpp"
#include "neuromech/io/storage.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

void bindContact(py::module_& m) {
    py::class_<ExternalForceSpec>(m, "ExternalForceSpec", "One ExternalForce of an ExternalLoads file.")
        .def_readonly("name", &ExternalForceSpec::name)
        .def_readonly("applied_to_body", &ExternalForceSpec::appliedToBody)
        .def_readonly("force_expressed_in", &ExternalForceSpec::forceExpressedIn)
        .def_readonly("point_expressed_in", &ExternalForceSpec::pointExpressedIn)
        .def_readonly("force_identifier", &ExternalForceSpec::forceIdentifier)
        .def_readonly("point_identifier", &ExternalForceSpec::pointIdentifier)
        .def_readonly("torque_identifier", &ExternalForceSpec::torqueIdentifier)
        .def_readonly("disabled", &ExternalForceSpec::disabled);
    py::class_<ExternalLoadsSpec>(m, "ExternalLoadsSpec", "An OpenSim ExternalLoads .xml.")
        .def_readonly("name", &ExternalLoadsSpec::name)
        .def_readonly("source_file", &ExternalLoadsSpec::sourceFile)
        .def_readonly("data_file", &ExternalLoadsSpec::dataFile)
        .def_readonly("resolved_data_file", &ExternalLoadsSpec::resolvedDataFile)
        .def_readonly("lowpass_cutoff_for_load_kinematics", &ExternalLoadsSpec::lowpassCutoffForLoadKinematics)
        .def_readonly("forces", &ExternalLoadsSpec::forces);
    m.def("read_external_loads", &readExternalLoads, py::arg("path"),
          "Reads an ExternalLoads .xml; ValueError names file, line and element.");

    py::class_<ExternalLoads>(m, "ExternalLoads",
                              "Measured loads resolved against a model: body forces at any time, "
                              "from natural cubic splines through the data (as OpenSim's GCVSpline).")
        .def(py::init([](const PyModel& pm, const ExternalLoadsSpec& spec, const TimeSeriesTable& data) {
                 return ExternalLoads(pm.M(), spec, data);
             }),
             py::arg("model"), py::arg("spec"), py::arg("data"))
        .def_property_readonly("num_forces", &ExternalLoads::numForces)
        .def(
            "body_forces",
            [](const ExternalLoads& el, PyModel& pm, const Eigen::VectorXd& q, double t) {
                pm.pose(q);
                BodyForces f = BodyForces::Zero(pm.M().numBodies(), 6);
                el.addBodyForces(pm.M(), pm.D(), t, f);
                return f;
            },
            py::arg("model"), py::arg("q"), py::arg("t"),
            "(num_bodies, 6) rows (torque, force) in ground at each body origin, at time t [s] "
            "and pose q; pass to Model.inverse_dynamics(..., body_forces=...).");
}
