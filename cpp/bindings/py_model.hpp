#pragma once
// The Python-side Model: an immutable C++ Model plus one Data workspace for convenience calls.
#include <pybind11/pybind11.h>

#include <memory>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/multibody/model.hpp"

namespace neuromech::py_bindings {

namespace py = pybind11;

// A built model plus a workspace for convenience calls from Python.
struct PyModel {
    ModelPtr model;
    std::unique_ptr<Data> data;
    explicit PyModel(ModelPtr m) : model(std::move(m)), data(std::make_unique<Data>(*model)) {}
    const Model& M() const { return *model; }
    Data& D() { return *data; }
    int body(const py::object& b) const {
        if (py::isinstance<py::str>(b)) return model->bodyIndex(b.cast<std::string>());
        const int i = b.cast<int>();
        if (i < 0 || i >= model->numBodies())
            failIndex("body index ", i, " out of range [0, ", model->numBodies(), ")");
        return i;
    }
    void pose(const Eigen::VectorXd& q) { setPosition(M(), D(), q); }
    void state(const Eigen::VectorXd& q, const Eigen::VectorXd& u) { setState(M(), D(), q, u); }
};

}  // namespace neuromech::py_bindings
