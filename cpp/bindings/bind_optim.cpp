// Bindings for optim/: inverse kinematics (and, as they land, static optimization).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "neuromech/optim/bounded_qp.hpp"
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
    py::class_<InverseKinematicsReport>(m, "InverseKinematicsReport",
                                        "What one IK frame solve did.")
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
                 p->solver = std::make_unique<InverseKinematicsSolver>(
                     *p->model, std::move(markers), std::move(mw), std::move(coords), std::move(cw),
                     s);
                 return p;
             }),
             py::arg("model"), py::arg("markers"), py::arg("marker_weights"),
             py::arg("coordinates"), py::arg("coordinate_weights"), py::arg("max_iterations") = 200)
        .def(
            "solve",
            [](PyIK& p, Eigen::VectorXd q, const Eigen::MatrixXd& targets,
               const Eigen::VectorXd& ct) {
                py::gil_scoped_release release;
                InverseKinematicsReport r = p.solver->solve(*p.data, q, targets, ct);
                return std::make_tuple(q, r, Eigen::VectorXd(p.solver->markerErrors()));
            },
            py::arg("q0"), py::arg("targets"), py::arg("coordinate_targets"),
            "Returns (q, report, per-marker errors [m]). targets: (markers, 3) in ground [m], NaN "
            "rows "
            "for missing markers.");
    py::enum_<BoundedQPResult::Status>(m, "QPStatus")
        .value("optimal", BoundedQPResult::Status::Optimal)
        .value("infeasible", BoundedQPResult::Status::Infeasible)
        .value("iteration_limit", BoundedQPResult::Status::IterationLimit);
    py::class_<BoundedQPResult>(m, "BoundedQPResult", "Outcome of a BoundedQP solve.")
        .def_readonly("status", &BoundedQPResult::status)
        .def_readonly("iterations", &BoundedQPResult::iterations)
        .def_readonly("phase1_iterations", &BoundedQPResult::phase1Iterations)
        .def_readonly("cost", &BoundedQPResult::cost)
        .def_readonly("equality_residual", &BoundedQPResult::equalityResidual)
        .def_readonly("unmet_rows", &BoundedQPResult::unmetRows);
    py::class_<BoundedQP>(m, "BoundedQP",
                          "min 1/2 sum w x^2 s.t. A x = b, lo <= x <= hi (static optimization); "
                          "warm started from the previous solve's multipliers.")
        .def(py::init<int, int>(), py::arg("m"), py::arg("n"))
        .def(
            "solve",
            [](BoundedQP& qp, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
               const Eigen::VectorXd& w, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
               int maxIterations) {
                Eigen::VectorXd x = Eigen::VectorXd::Zero(A.cols());
                BoundedQPResult r = qp.solve(A, b, w, lo, hi, x, maxIterations);
                return std::make_tuple(x, r);
            },
            py::arg("A"), py::arg("b"), py::arg("w"), py::arg("lo"), py::arg("hi"),
            py::arg("max_iterations") = 500, "Returns (x, result).")
        .def_property_readonly("multipliers",
                               [](const BoundedQP& qp) { return Eigen::VectorXd(qp.lambda()); })
        .def_property_readonly("bound_multipliers", [](const BoundedQP& qp) {
            return Eigen::VectorXd(qp.boundMultipliers());
        });
}
