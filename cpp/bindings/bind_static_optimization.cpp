// Bindings for static optimization: OpenSim's muscle force per unit activation and the Ipopt
// solver (general exponent, cross-check of BoundedQP).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <optional>
#include <tuple>
#include <vector>

#include "neuromech/contact/external_loads.hpp"
#include "neuromech/muscle/inextensible_tendon_force.hpp"
#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/optim/static_optimization_ipopt.hpp"
#include "neuromech/optim/static_optimization_trial.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

namespace {
// Keeps the Python model and path set alive with the C++ trial that refers to them.
struct PyTrial {
    py::object modelRef, pathsRef;
    std::unique_ptr<Data> data;
    std::unique_ptr<StaticOptimizationTrial> trial;
};
}  // namespace

void bindStaticOptimization(py::module_& m) {
    py::class_<InextensibleTendonForce>(m, "InextensibleTendonForce", R"doc(
Muscle force per unit activation [N] as OpenSim 4.6's StaticOptimization computes it with
use_muscle_physiology = true (calcInextensibleTendonActiveFiberForce(s, 1)): the active fiber
force at full activation with a rigid tendon, from the MTU length and lengthening speed (force-
length and force-velocity; Thelen2003Muscle and Millard2012EquilibriumMuscle along the tendon,
DeGrooteFregly2016Muscle along the fiber, as OpenSim). No passive fiber force enters (OpenSim
overrides the muscles' actuation with a * this force).)doc")
        .def(py::init([](const MuscleSet& ms) {
                 std::vector<MuscleSpec> specs;
                 for (int i = 0; i < ms.size(); ++i) specs.push_back(ms.spec(i));
                 return InextensibleTendonForce(specs);
             }),
             py::arg("muscles"), "Compiles the muscles of a MuscleSet (same order).")
        .def("__len__", &InextensibleTendonForce::size)
        .def(
            "calc",
            [](const InextensibleTendonForce& f, const Eigen::VectorXd& l,
               const Eigen::VectorXd& v) {
                Eigen::VectorXd out(f.size());
                f.calc(l, v, out);
                return out;
            },
            py::arg("lengths"), py::arg("speeds"),
            "Force per unit activation [N] per muscle at MTU lengths [m] and lengthening speeds "
            "[m/s].");

    py::enum_<IpoptSOResult::Status>(m, "IpoptSOStatus")
        .value("optimal", IpoptSOResult::Status::Optimal)
        .value("infeasible", IpoptSOResult::Status::Infeasible)
        .value("failed", IpoptSOResult::Status::Failed);
    py::class_<IpoptSOResult>(m, "IpoptSOResult", "Outcome of a StaticOptimizationIpopt solve.")
        .def_readonly("status", &IpoptSOResult::status)
        .def_readonly("ipopt_status", &IpoptSOResult::ipoptStatus)
        .def_readonly("iterations", &IpoptSOResult::iterations)
        .def_readonly("cost", &IpoptSOResult::cost)
        .def_readonly("equality_residual", &IpoptSOResult::equalityResidual)
        .def_readonly("message", &IpoptSOResult::message);
    py::class_<StaticOptimizationIpopt>(m, "StaticOptimizationIpopt",
                                        "min sum w |x|^p s.t. A x = b, lo <= x <= hi, by Ipopt "
                                        "(exact derivatives; limited-memory Hessian for p < 2).")
        .def(py::init([](int rows, int cols, double exponent, double tol, double constrTol,
                         int maxIter) {
                 IpoptSOSettings s;
                 s.exponent = exponent;
                 s.tolerance = tol;
                 s.constraintTolerance = constrTol;
                 s.maxIterations = maxIter;
                 return std::make_unique<StaticOptimizationIpopt>(rows, cols, s);
             }),
             py::arg("m"), py::arg("n"), py::arg("exponent") = 2.0, py::arg("tolerance") = 1e-12,
             py::arg("constraint_tolerance") = 1e-10, py::arg("max_iterations") = 1000)
        .def(
            "solve",
            [](StaticOptimizationIpopt& s, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
               const Eigen::VectorXd& w, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
               Eigen::VectorXd x0) {
                IpoptSOResult r;
                {
                    py::gil_scoped_release release;
                    r = s.solve(A, b, w, lo, hi, x0);
                }
                return std::make_tuple(x0, r);
            },
            py::arg("A"), py::arg("b"), py::arg("w"), py::arg("lo"), py::arg("hi"), py::arg("x0"),
            "Returns (x, result); x0 is the starting point.");

    py::class_<PyTrial>(m, "StaticOptimizationTrial", R"doc(
Static optimization of a whole trial in C++ (exponent 2, BoundedQP warm started frame to frame):
per frame inverse dynamics with external loads, moment arms, muscle force per unit activation
(maximum isometric force, or OpenSim's rigid-tendon active force with physiology) and the
actuators' generalized forces; allocation-free per frame. Used by
neuromech.tools.run_static_optimization.)doc")
        .def(py::init([](py::object model, py::object paths, std::vector<int> pathRows,
                         Eigen::VectorXd fmax, py::object muscles, std::vector<int> muscleIndices,
                         py::list actuators, Eigen::VectorXd lo, Eigen::VectorXd hi) {
                 PyModel& pm = model.cast<PyModel&>();
                 const PathSet& ps = paths.cast<const PathSet&>();
                 std::optional<InextensibleTendonForce> phys;
                 if (!muscles.is_none()) {
                     const MuscleSet& ms = muscles.cast<const MuscleSet&>();
                     std::vector<MuscleSpec> specs;
                     for (int i : muscleIndices) specs.push_back(ms.spec(i));
                     phys.emplace(specs);
                 }
                 std::vector<SOActuatorSpec> acts;
                 for (py::handle h : actuators) {
                     py::dict d = h.cast<py::dict>();
                     SOActuatorSpec a;
                     const std::string kind = d["kind"].cast<std::string>();
                     a.kind = kind == "CoordinateActuator" ? SOActuatorSpec::Kind::Coordinate
                              : kind == "PointActuator"    ? SOActuatorSpec::Kind::Point
                              : kind == "TorqueActuator"
                                  ? SOActuatorSpec::Kind::Torque
                                  : (fail("unknown actuator kind '", kind, "'"),
                                     SOActuatorSpec::Kind::Coordinate);
                     a.optimalForce = d["optimal_force"].cast<double>();
                     a.coordinate = d["coordinate"].cast<int>();
                     a.body = d["body"].cast<int>();
                     a.bodyB = d["body_b"].cast<int>();
                     a.point = d["point"].cast<Eigen::Vector3d>();
                     a.direction = d["direction"].cast<Eigen::Vector3d>();
                     a.pointIsGlobal = d["point_is_global"].cast<bool>();
                     a.forceIsGlobal = d["force_is_global"].cast<bool>();
                     acts.push_back(a);
                 }
                 auto p = std::make_unique<PyTrial>();
                 p->modelRef = model;
                 p->pathsRef = paths;
                 p->data = std::make_unique<Data>(pm.M());
                 p->trial = std::make_unique<StaticOptimizationTrial>(
                     pm.M(), ps, std::move(pathRows), std::move(fmax), std::move(phys),
                     std::move(acts), std::move(lo), std::move(hi));
                 return p;
             }),
             py::arg("model"), py::arg("paths"), py::arg("path_rows"),
             py::arg("max_isometric_forces"), py::arg("muscles"), py::arg("muscle_indices"),
             py::arg("actuators"), py::arg("lower"), py::arg("upper"),
             "muscles: a MuscleSet for physiology (muscle_indices: its index of each SO muscle) or "
             "None; "
             "actuators: dicts with kind, optimal_force, coordinate (u index), body, body_b (body "
             "indices, -1 none), point, direction, point_is_global, force_is_global.")
        .def(
            "solve",
            [](PyTrial& p, const Eigen::VectorXd& times, const Eigen::MatrixXd& Q,
               const Eigen::MatrixXd& U, const Eigen::MatrixXd& QDD, py::object loads) {
                const int F = static_cast<int>(times.size());
                const Model& model = p.modelRef.cast<PyModel&>().M();
                const int n = p.trial->numMuscles() + p.trial->numActuators();
                if (Q.rows() != F || U.rows() != F || QDD.rows() != F || Q.cols() != model.nq() ||
                    U.cols() != model.nu() || QDD.cols() != model.nu())
                    fail("StaticOptimizationTrial.solve: Q, U, QDD must be (", F,
                         ", nq/nu); found (", Q.rows(), ", ", Q.cols(), "), (", U.rows(), ", ",
                         U.cols(), "), (", QDD.rows(), ", ", QDD.cols(), ")");
                const ExternalLoads* el =
                    loads.is_none() ? nullptr : &loads.cast<const ExternalLoads&>();
                Eigen::MatrixXd X(F, n), Fo(F, n);
                Eigen::VectorXi status(F), iters(F);
                Eigen::VectorXd resid(F), kkt(F), frameSeconds(F);
                py::dict failed;
                std::vector<std::tuple<int, Eigen::MatrixXd, Eigen::VectorXd>> bad;
                double seconds = 0;
                {
                    py::gil_scoped_release release;
                    Eigen::VectorXd x = Eigen::VectorXd::Zero(n), f(n), q(model.nq()),
                                    u(model.nu()), qdd(model.nu());
                    const auto t0 = std::chrono::steady_clock::now();
                    for (int k = 0; k < F; ++k) {
                        q = Q.row(k).transpose();
                        u = U.row(k).transpose();
                        qdd = QDD.row(k).transpose();
                        const auto tf = std::chrono::steady_clock::now();
                        SOFrameReport r =
                            el ? p.trial->solveFrame(*p.data, times[k], q, u, qdd, *el, x, f)
                               : p.trial->solveFrame(*p.data, q, u, qdd, nullptr, x, f);
                        frameSeconds[k] =
                            std::chrono::duration<double>(std::chrono::steady_clock::now() - tf)
                                .count();
                        X.row(k) = x.transpose();
                        Fo.row(k) = f.transpose();
                        status[k] = static_cast<int>(r.status);
                        iters[k] = r.iterations;
                        resid[k] = r.torqueResidual;
                        kkt[k] = r.kktError;
                        if (r.status != BoundedQPResult::Status::Optimal)
                            bad.emplace_back(k, p.trial->A(), p.trial->tau());
                    }
                    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                                  .count();
                }
                for (auto& [k, A, tau] : bad) failed[py::int_(k)] = py::make_tuple(A, tau);
                py::dict out;
                out["frame_seconds"] = frameSeconds;
                out["x"] = X;
                out["forces"] = Fo;
                out["status"] = status;
                out["iterations"] = iters;
                out["torque_residual"] = resid;
                out["kkt_error"] = kkt;
                out["failed"] = failed;
                out["seconds"] = seconds;
                return out;
            },
            py::arg("times"), py::arg("q"), py::arg("u"), py::arg("qdd"),
            py::arg("external_loads") = py::none(),
            "Solves every frame (rows of q [F x nq], u, qdd [F x nu] at times [F]). Returns a "
            "dict: x and "
            "forces [F x n], status (0 optimal, 1 infeasible, 2 iteration limit), iterations, "
            "torque_residual, kkt_error [F], failed {frame: (A, tau)}, seconds (C++ wall time "
            "of the frame loop, external loads included) and frame_seconds [F] (each frame's "
            "solve).");
}
