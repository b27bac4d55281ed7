// Bindings for static optimization: OpenSim's muscle force per unit activation and the Ipopt
// solver (general exponent, cross-check of BoundedQP).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <vector>

#include "neuromech/muscle/inextensible_tendon_force.hpp"
#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/optim/static_optimization_ipopt.hpp"

namespace py = pybind11;
using namespace neuromech;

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
}
