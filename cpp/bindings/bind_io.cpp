// Bindings for io/: .osim reading.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "neuromech/io/osim_reader.hpp"

namespace py = pybind11;
using namespace neuromech;

void bindIo(py::module_& m) {
    m.def(
        "read_osim",
        [](const std::string& path, bool strict) {
            OsimReadOptions o;
            o.strict = strict;
            py::gil_scoped_release release;
            return readOsim(path, o);
        },
        py::arg("path"), py::arg("strict") = true,
        "Reads an OpenSim .osim file (format 30000 or 40000-40600) into a ModelSpec. Raises "
        "ValueError naming the file, line and element when the file is malformed.");
    m.def(
        "read_osim_string",
        [](const std::string& xml, const std::string& source, bool strict) {
            OsimReadOptions o;
            o.strict = strict;
            return readOsimString(xml, source, o);
        },
        py::arg("xml"), py::arg("source") = "<string>", py::arg("strict") = true,
        "Reads a model from .osim XML text into a ModelSpec.");
}
