// Bindings for core/: small numerical utilities.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "neuromech/core/error.hpp"
#include "neuromech/core/expression.hpp"
#include "neuromech/core/natural_cubic_spline.hpp"
#include "neuromech/core/smoothing_spline.hpp"

namespace py = pybind11;
using namespace neuromech;

void bindCore(py::module_& m) {
    py::class_<NaturalCubicSpline>(m, "NaturalCubicSpline",
                                   "Interpolating natural cubic spline of several columns.")
        .def(py::init<const Eigen::VectorXd&, const Eigen::MatrixXd&>(), py::arg("x"), py::arg("y"))
        .def(
            "__call__",
            [](const NaturalCubicSpline& s, double x, int order) {
                Eigen::VectorXd out(s.numColumns());
                s.evaluate(x, order, out);
                return out;
            },
            py::arg("x"), py::arg("order") = 0, "Values (order 0) or derivatives (1, 2) at x.");
    py::class_<SmoothingSpline>(m, "SmoothingSpline",
                                "Woltring's GCV spline (Simbody SplineFitter) of several columns; "
                                "error_variance 0 interpolates, < 0 chooses smoothing by GCV.")
        .def(py::init<int, const Eigen::VectorXd&, const Eigen::MatrixXd&, double>(),
             py::arg("degree"), py::arg("x"), py::arg("y"), py::arg("error_variance") = 0.0)
        .def(
            "__call__",
            [](const SmoothingSpline& s, double x, int order) {
                Eigen::VectorXd out(s.numColumns());
                s.evaluate(x, order, out);
                return out;
            },
            py::arg("x"), py::arg("order") = 0, "Values or derivatives of every column at x.");
    py::class_<Expression>(m, "Expression",
                           "An arithmetic expression of named variables in the syntax of "
                           "OpenSim's ExpressionBasedCoordinateForce (Lepton): + - * / ^, "
                           "parentheses, sqrt exp log sin cos tan ... step delta abs min max. "
                           "ValueError naming the character for bad syntax or unknown names.")
        .def(py::init<const std::string&, std::vector<std::string>, const std::string&>(),
             py::arg("text"), py::arg("variables"), py::arg("where") = "")
        .def(
            "__call__",
            [](const Expression& e, const std::vector<double>& values) {
                checkSize("expression values", static_cast<Eigen::Index>(values.size()),
                          static_cast<Eigen::Index>(e.variables().size()));
                return e.evaluate(values.data());
            },
            py::arg("values"), "The value at `values` (one per variable, in order).")
        .def_property_readonly("text", &Expression::text)
        .def_property_readonly("variables", &Expression::variables);
}
