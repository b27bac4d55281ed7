// Bindings for multibody/: ModelSpec, Model and the kinematics/dynamics kernels.
// The Python Model wraps an immutable C++ Model with its own Data workspace; every method takes
// the state explicitly, so calls are pure functions of (model, state).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <mutex>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/multibody/model.hpp"
#include "neuromech/multibody/scaling.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

BodyForces toBodyForces(const PyModel& pm, const std::optional<RowMat>& f) {
    BodyForces out = BodyForces::Zero(pm.model->numBodies(), 6);
    if (!f) return out;
    if (f->rows() != pm.model->numBodies() || f->cols() != 6)
        fail("body_forces has shape (", f->rows(), ", ", f->cols(), "); expected (",
             pm.model->numBodies(),
             ", 6): one row (torque xyz, force xyz in ground, at the body "
             "origin) per body, ground first");
    out = *f;
    return out;
}

}  // namespace

void bindMultibody(py::module_& m) {
    py::class_<BodySpec>(m, "BodySpec",
                         "A rigid body: mass [kg], mass center [m], central inertia [kg m^2].")
        .def(py::init<>())
        .def_readwrite("name", &BodySpec::name)
        .def_readwrite("mass", &BodySpec::mass)
        .def_readwrite("mass_center", &BodySpec::massCenter)
        .def_readwrite("inertia", &BodySpec::inertia,
                       "Ixx Iyy Izz Ixy Ixz Iyz about the mass center")
        .def("__repr__", [](const BodySpec& b) {
            return message("BodySpec('", b.name, "', mass=", b.mass, ")");
        });
    py::class_<MarkerSpec>(m, "MarkerSpec", "A marker fixed on a body [m, body frame].")
        .def(py::init<>())
        .def_readwrite("name", &MarkerSpec::name)
        .def_readwrite("body", &MarkerSpec::body)
        .def_readwrite("location", &MarkerSpec::location);
    py::class_<CoordinateSpec>(m, "CoordinateSpec", "A generalized coordinate (radians or meters).")
        .def_readwrite("name", &CoordinateSpec::name)
        .def_readwrite("default_value", &CoordinateSpec::defaultValue)
        .def_readwrite("default_speed", &CoordinateSpec::defaultSpeed)
        .def_readwrite("range_min", &CoordinateSpec::rangeMin)
        .def_readwrite("range_max", &CoordinateSpec::rangeMax)
        .def_readwrite("clamped", &CoordinateSpec::clamped)
        .def_readwrite("locked", &CoordinateSpec::locked)
        .def_readwrite("rotational", &CoordinateSpec::rotational);
    py::class_<JointSpec>(m, "JointSpec", "A joint between a parent and a child frame.")
        .def_readonly("name", &JointSpec::name)
        .def_property_readonly("type",
                               [](const JointSpec& j) {
                                   static const char* n[] = {
                                       "WeldJoint",   "PinJoint",    "SliderJoint",
                                       "BallJoint",   "FreeJoint",   "UniversalJoint",
                                       "PlanarJoint", "GimbalJoint", "CustomJoint"};
                                   return std::string(n[static_cast<int>(j.type)]);
                               })
        .def_property_readonly("parent_body", [](const JointSpec& j) { return j.parentFrame.body; })
        .def_property_readonly("child_body", [](const JointSpec& j) { return j.childFrame.body; })
        .def_readwrite("coordinates", &JointSpec::coordinates);
    py::class_<RawElementSpec>(m, "RawElementSpec", "An element kept as XML for a later module.")
        .def_readonly("type", &RawElementSpec::type)
        .def_readonly("name", &RawElementSpec::name)
        .def_readonly("xml", &RawElementSpec::xml)
        .def_readonly("line", &RawElementSpec::line);
    py::class_<ModelSpec>(m, "ModelSpec",
                          "An editable model description (what an .osim file says).")
        .def(py::init<>())
        .def_readwrite("name", &ModelSpec::name)
        .def_readonly("source_file", &ModelSpec::sourceFile)
        .def_readonly("format_version", &ModelSpec::formatVersion)
        .def_readwrite("gravity", &ModelSpec::gravity)
        .def_readwrite("bodies", &ModelSpec::bodies)
        .def_readwrite("joints", &ModelSpec::joints)
        .def_readwrite("markers", &ModelSpec::markers)
        .def_readonly("forces", &ModelSpec::forces)
        .def_readonly("contact_geometry", &ModelSpec::contactGeometry)
        .def_readonly("warnings", &ModelSpec::warnings)
        .def("lock_coordinates", &lockCoordinates, py::arg("names"),
             py::arg("values") = std::vector<double>{},
             "Copy with the named coordinates frozen (at `values`, or their defaults).")
        .def(
            "scaled",
            [](const ModelSpec& s, double length, double mass, std::map<std::string, double> bl,
               std::map<std::string, double> bm) {
                ScaleFactors f;
                f.length = length;
                f.mass = mass;
                f.bodyLength = std::move(bl);
                f.bodyMass = std::move(bm);
                return scaleModel(s, f);
            },
            py::arg("length") = 1.0, py::arg("mass") = 1.0,
            py::arg("body_length") = std::map<std::string, double>{},
            py::arg("body_mass") = std::map<std::string, double>{},
            "Copy scaled uniformly and/or per body in length and mass (inertia ~ m L^2).");

    py::class_<PyModel>(
        m, "Model",
        "An immutable multibody model built from a ModelSpec. State-taking methods "
        "are pure: each sets q (and u) and returns fresh arrays. Angles in radians.")
        .def(py::init([](const ModelSpec& s) {
                 py::gil_scoped_release r;
                 return new PyModel(Model::build(s));
             }),
             py::arg("spec"))
        .def_property_readonly("spec", [](const PyModel& p) { return p.M().spec(); })
        .def_property_readonly("name", [](const PyModel& p) { return p.M().name(); })
        .def_property_readonly("nq", [](const PyModel& p) { return p.M().nq(); })
        .def_property_readonly("nu", [](const PyModel& p) { return p.M().nu(); })
        .def_property_readonly("num_bodies", [](const PyModel& p) { return p.M().numBodies(); })
        .def_property_readonly("total_mass", [](const PyModel& p) { return p.M().totalMass(); })
        .def_property_readonly("gravity", [](const PyModel& p) { return Vec(p.M().gravity()); })
        .def_property_readonly("coordinate_names",
                               [](const PyModel& p) { return p.M().coordinateNames(); })
        .def_property_readonly("coordinate_is_rotational",
                               [](const PyModel& p) { return p.M().coordinateIsRotational(); })
        .def_property_readonly("body_names", [](const PyModel& p) { return p.M().bodyNames(); })
        .def_property_readonly("joint_names", [](const PyModel& p) { return p.M().jointNames(); })
        .def_property_readonly("marker_names", [](const PyModel& p) { return p.M().markerNames(); })
        .def_property_readonly("default_q", [](const PyModel& p) { return p.M().defaultQ(); })
        .def_property_readonly("default_u", [](const PyModel& p) { return p.M().defaultU(); })
        .def_property_readonly("range_min", [](const PyModel& p) { return p.M().rangeMin(); })
        .def_property_readonly("range_max", [](const PyModel& p) { return p.M().rangeMax(); })
        .def("coordinate_index",
             [](const PyModel& p, const std::string& n) { return p.M().coordinateIndex(n); })
        .def("body_index",
             [](const PyModel& p, const std::string& n) { return p.M().bodyIndex(n); })
        .def("marker_index",
             [](const PyModel& p, const std::string& n) { return p.M().markerIndex(n); })
        .def("body_mass",
             [](const PyModel& p, const py::object& b) { return p.M().bodyMass(p.body(b)); })
        .def("body_mass_center",
             [](const PyModel& p, const py::object& b) {
                 return Vec(p.M().bodyMassCenter(p.body(b)));
             })
        .def("summary", [](const PyModel& p) { return p.M().summary(); })
        .def("__repr__", [](const PyModel& p) { return p.M().summary(); })
        .def(
            "mass_matrix",
            [](PyModel& p, const Vec& q) {
                p.pose(q);
                computeMassMatrix(p.M(), p.D());
                return Mat(p.D().M);
            },
            py::arg("q"), "M(q) [nu x nu].")
        .def(
            "bias",
            [](PyModel& p, const Vec& q, const Vec& u) {
                p.state(q, u);
                computeBias(p.M(), p.D());
                return Vec(p.D().bias);
            },
            py::arg("q"), py::arg("u"), "Coriolis/centrifugal/gyroscopic b(q,u) [nu].")
        .def(
            "gravity_force",
            [](PyModel& p, const Vec& q) {
                p.pose(q);
                computeGravity(p.M(), p.D());
                return Vec(p.D().gravity);
            },
            py::arg("q"), "g(q) with M qdd + b + g = tau [nu].")
        .def(
            "inverse_dynamics",
            [](PyModel& p, const Vec& q, const Vec& u, const Vec& qdd,
               const std::optional<RowMat>& f) {
                p.state(q, u);
                BodyForces bf = toBodyForces(p, f);
                computeInverseDynamics(p.M(), p.D(), qdd, f ? &bf : nullptr);
                return Vec(p.D().tau);
            },
            py::arg("q"), py::arg("u"), py::arg("qdd"), py::arg("body_forces") = py::none(),
            "tau = M qdd + b + g - J^T F_ext - F_c, F_c the model's passive coordinate forces "
            "(coordinate_forces). body_forces: (num_bodies, 6) rows of torque and force in "
            "ground at each body origin.")
        .def_property_readonly(
            "coordinate_force_names",
            [](const PyModel& p) { return p.M().coordinateForces().elementNames(); },
            "Names of the model's passive coordinate forces (CoordinateLimitForce, then "
            "SpringGeneralizedForce, then ExpressionBasedCoordinateForce; disabled ones left "
            "out), which inverse and forward dynamics apply.")
        .def(
            "coordinate_forces",
            [](const PyModel& p, const Vec& q, const Vec& u,
               const std::optional<std::vector<std::string>>& names) {
                const Model& m = p.M();
                checkSize("q", q.size(), m.nq());
                checkSize("u", u.size(), m.nu());
                const CoordinateForces& f = m.coordinateForces();
                Vec out = Vec::Zero(m.nu());
                if (!names) {
                    addCoordinateForces(f, q, u, out);
                    return out;
                }
                const std::vector<std::string> all = f.elementNames();
                std::vector<bool> mask(all.size(), false);
                for (const std::string& n : *names) {
                    const auto it = std::find(all.begin(), all.end(), n);
                    if (it == all.end())
                        failIndex("coordinate force '", n, "' is not one of the model's ",
                                  all.size(), " passive coordinate forces");
                    mask[it - all.begin()] = true;
                }
                addCoordinateForces(f, q, u, out, &mask);
                return out;
            },
            py::arg("q"), py::arg("u"), py::arg("names") = py::none(),
            "F_c(q, u) [nu]: the generalized forces [N m or N] of the model's passive coordinate "
            "forces (all, or the named ones) at q [rad or m] and u; IndexError for an unknown "
            "name.")
        .def(
            "forward_dynamics",
            [](PyModel& p, const Vec& q, const Vec& u, const Vec& tau,
               const std::optional<RowMat>& f) {
                p.state(q, u);
                BodyForces bf = toBodyForces(p, f);
                computeForwardDynamics(p.M(), p.D(), tau, f ? &bf : nullptr);
                return Vec(p.D().qdd);
            },
            py::arg("q"), py::arg("u"), py::arg("tau"), py::arg("body_forces") = py::none(),
            "qdd = M^-1 (tau - b - g + J^T F_ext + F_c), O(n).")
        .def(
            "minv_times",
            [](PyModel& p, const Vec& q, const Vec& v) {
                p.pose(q);
                Vec out(p.M().nu());
                multiplyByMInv(p.M(), p.D(), v, out);
                return out;
            },
            py::arg("q"), py::arg("v"), "M(q)^-1 v in O(n).")
        .def(
            "marker_positions",
            [](PyModel& p, const Vec& q) {
                p.pose(q);
                computeMarkerPositions(p.M(), p.D());
                return Mat(p.D().markers);
            },
            py::arg("q"), "All marker positions in ground [num_markers x 3] m.")
        .def(
            "body_transform",
            [](PyModel& p, const Vec& q, const py::object& b) {
                p.pose(q);
                return Eigen::Matrix4d(calcBodyTransform(p.M(), p.D(), p.body(b)).matrix());
            },
            py::arg("q"), py::arg("body"), "4x4 homogeneous transform of the body frame in ground.")
        .def(
            "station_position",
            [](PyModel& p, const Vec& q, const py::object& b, const Eigen::Vector3d& s) {
                p.pose(q);
                return Eigen::Vector3d(calcStationPosition(p.M(), p.D(), p.body(b), s));
            },
            py::arg("q"), py::arg("body"), py::arg("station"))
        .def(
            "station_velocity",
            [](PyModel& p, const Vec& q, const Vec& u, const py::object& b,
               const Eigen::Vector3d& s) {
                p.state(q, u);
                return Eigen::Vector3d(calcStationVelocity(p.M(), p.D(), p.body(b), s));
            },
            py::arg("q"), py::arg("u"), py::arg("body"), py::arg("station"))
        .def(
            "station_jacobian",
            [](PyModel& p, const Vec& q, const py::object& b, const Eigen::Vector3d& s) {
                p.pose(q);
                Mat J;
                calcStationJacobian(p.M(), p.D(), p.body(b), s, J);
                return J;
            },
            py::arg("q"), py::arg("body"), py::arg("station"), "[3 x nu] with v = J u.")
        .def(
            "station_jdot_u",
            [](PyModel& p, const Vec& q, const Vec& u, const py::object& b,
               const Eigen::Vector3d& s) {
                p.state(q, u);
                return Eigen::Vector3d(calcStationJdotU(p.M(), p.D(), p.body(b), s));
            },
            py::arg("q"), py::arg("u"), py::arg("body"), py::arg("station"), "Jdot u [m/s^2].")
        .def(
            "frame_jacobian",
            [](PyModel& p, const Vec& q, const py::object& b) {
                p.pose(q);
                Mat J;
                calcFrameJacobian(p.M(), p.D(), p.body(b), J);
                return J;
            },
            py::arg("q"), py::arg("body"), "[6 x nu]: angular rows then linear (body origin).")
        .def(
            "center_of_mass",
            [](PyModel& p, const Vec& q) {
                p.pose(q);
                computeCenterOfMass(p.M(), p.D());
                return Eigen::Vector3d(p.D().com);
            },
            py::arg("q"), "System mass center in ground [m].")
        .def(
            "center_of_mass_jacobian",
            [](PyModel& p, const Vec& q) {
                p.pose(q);
                computeCenterOfMass(p.M(), p.D());
                return Mat(p.D().comJacobian);
            },
            py::arg("q"), "[3 x nu].")
        .def(
            "center_of_mass_velocity",
            [](PyModel& p, const Vec& q, const Vec& u) {
                p.state(q, u);
                computeCenterOfMass(p.M(), p.D(), true);
                return Eigen::Vector3d(p.D().comVelocity);
            },
            py::arg("q"), py::arg("u"))
        .def(
            "center_of_mass_jdot_u",
            [](PyModel& p, const Vec& q, const Vec& u) {
                p.state(q, u);
                computeCenterOfMass(p.M(), p.D(), true);
                return Eigen::Vector3d(p.D().comJdotU);
            },
            py::arg("q"), py::arg("u"));
}
