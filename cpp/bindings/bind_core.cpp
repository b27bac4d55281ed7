// Bindings for core/: small numerical utilities.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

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
}
