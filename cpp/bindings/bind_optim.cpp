// Bindings for optim/: inverse kinematics (and, as they land, static optimization).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "neuromech/optim/inverse_kinematics.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

namespace {
// The solver keeps a reference to the C++ Model; hold the Python model alive with it.
struct PyIK {
    ModelPtr model;
    std::unique_ptr<Data> data;
    std::unique_ptr<InverseKinematicsSolver> solver;
};
}  // namespace

void bindOptim(py::module_& m) {
    py::class_<InverseKinematicsReport>(m, "InverseKinematicsReport", "What one IK frame solve did.")
        .def_readonly("iterations", &InverseKinematicsReport::iterations)
        .def_readonly("converged", &InverseKinematicsReport::converged)
        .def_readonly("cost", &InverseKinematicsReport::cost)
        .def_readonly("rms_marker_error", &InverseKinematicsReport::rmsMarkerError)
        .def_readonly("max_marker_error", &InverseKinematicsReport::maxMarkerError)
        .def_readonly("max_error_marker", &InverseKinematicsReport::maxErrorMarker)
        .def_readonly("markers_used", &InverseKinematicsReport::markersUsed);
    py::class_<PyIK>(m, "InverseKinematicsSolver",
                     "Weighted least-squares marker and coordinate-task fit, one frame at a time "
                     "(Levenberg-Marquardt, analytic Jacobians).")
        .def(py::init([](const PyModel& pm, std::vector<int> markers, std::vector<double> mw,
                         std::vector<int> coords, std::vector<double> cw, int maxIterations) {
                 auto p = new PyIK;
                 p->model = pm.model;
                 p->data = std::make_unique<Data>(*p->model);
                 InverseKinematicsSettings s;
                 s.maxIterations = maxIterations;
                 p->solver = std::make_unique<InverseKinematicsSolver>(*p->model, std::move(markers), std::move(mw),
                                                                       std::move(coords), std::move(cw), s);
                 return p;
             }),
             py::arg("model"), py::arg("markers"), py::arg("marker_weights"), py::arg("coordinates"),
             py::arg("coordinate_weights"), py::arg("max_iterations") = 200)
        .def(
            "solve",
            [](PyIK& p, Eigen::VectorXd q, const Eigen::MatrixXd& targets, const Eigen::VectorXd& ct) {
                py::gil_scoped_release release;
                InverseKinematicsReport r = p.solver->solve(*p.data, q, targets, ct);
                return std::make_tuple(q, r, Eigen::VectorXd(p.solver->markerErrors()));
            },
            py::arg("q0"), py::arg("targets"), py::arg("coordinate_targets"),
            "Returns (q, report, per-marker errors [m]). targets: (markers, 3) in ground [m], NaN rows "
            "for missing markers.");
}
