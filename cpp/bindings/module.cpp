// neuromech._core: the C++ core. Bindings are split by area (bind_<area>.cpp).
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bindIo(py::module_& m);
void bindMultibody(py::module_& m);
void bindBench(py::module_& m);
void bindContact(py::module_& m);
void bindCore(py::module_& m);
void bindMuscle(py::module_& m);
void bindOptim(py::module_& m);
void bindMuscleModels(py::module_& m);
void bindSim(py::module_& m);
void bindSimLoop(py::module_& m);
void bindStaticOptimization(py::module_& m);
void bindControl(py::module_& m);
void bindBalance(py::module_& m);

PYBIND11_MODULE(_core, m) {
    m.doc() = "neuromech C++ core: OpenSim model import, multibody kinematics and dynamics.";
    bindCore(m);
    bindMultibody(m);
    bindIo(m);
    bindContact(m);
    bindMuscle(m);
    bindOptim(m);
    bindMuscleModels(m);
    bindSim(m);
    bindSimLoop(m);
    bindStaticOptimization(m);
    bindControl(m);
    bindBalance(m);
    bindBench(m);
}
