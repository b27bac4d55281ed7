// Bindings for muscle/: paths (and, as they land, muscle models and muscle-driven dynamics).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "neuromech/muscle/geometry_path.hpp"
#include "neuromech/muscle/path_reader.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

namespace {
// Every force element of the model that has a GeometryPath (muscles, path actuators, ligaments).
PathSet pathsOf(const Model& model) {
    std::vector<PathSpec> paths;
    std::vector<std::string> names;
    const ModelSpec& spec = model.spec();
    for (const RawElementSpec& f : spec.forces) {
        if (f.xml.find("<GeometryPath") == std::string::npos) continue;
        paths.push_back(readPathXml(
            f.xml, message(spec.sourceFile, ":", f.line, ": ", f.type, " '", f.name, "'")));
        names.push_back(f.name);
    }
    return PathSet(model, paths, names);
}
}  // namespace

void bindMuscle(py::module_& m) {
    py::class_<PathSet>(m, "PathSet",
                        "The muscle-tendon paths of a model (every force element with a "
                        "GeometryPath), resolved for fast lengths, speeds and moment arms.")
        .def(py::init([](const PyModel& pm) { return pathsOf(pm.M()); }), py::arg("model"))
        .def_property_readonly("names", &PathSet::names)
        .def("__len__", &PathSet::size)
        .def(
            "lengths",
            [](const PathSet& ps, PyModel& pm, const Eigen::VectorXd& q) {
                pm.pose(q);
                Eigen::VectorXd l(ps.size());
                ps.computeLengths(pm.M(), pm.D(), l);
                return l;
            },
            py::arg("model"), py::arg("q"), "Path lengths [m].")
        .def(
            "speeds",
            [](const PathSet& ps, PyModel& pm, const Eigen::VectorXd& q, const Eigen::VectorXd& u) {
                pm.state(q, u);
                Eigen::VectorXd s(ps.size());
                ps.computeSpeeds(pm.M(), pm.D(), s);
                return s;
            },
            py::arg("model"), py::arg("q"), py::arg("u"), "Lengthening speeds [m/s].")
        .def(
            "moment_arms",
            [](const PathSet& ps, PyModel& pm, const Eigen::VectorXd& q) {
                pm.pose(q);
                Eigen::MatrixXd R(ps.size(), pm.M().nu());
                ps.computeMomentArms(pm.M(), pm.D(), R);
                return R;
            },
            py::arg("model"), py::arg("q"), "Moment arms R = -dl/du [paths x nu].")
        .def(
            "active_points",
            [](const PathSet& ps, PyModel& pm, const Eigen::VectorXd& q, int i) {
                pm.pose(q);
                return ps.activePoints(pm.M(), pm.D(), i);
            },
            py::arg("model"), py::arg("q"), py::arg("index"),
            "Ground positions of the active points.");
}
