// Bindings for contact/: measured external loads, sphere-half-space contact, support surfaces.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "neuromech/contact/contact_set.hpp"
#include "neuromech/contact/external_loads.hpp"
#include "neuromech/io/storage.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

namespace {

using Vec = Eigen::VectorXd;

void bindContactModels(py::module_& m) {
    py::class_<HuntCrossleyMaterial>(m, "HuntCrossleyMaterial",
                                     "Surface material of a Hunt-Crossley contact (SI units).")
        .def(py::init<>())
        .def(py::init([](double k, double c, double us, double ud, double uv) {
                 return HuntCrossleyMaterial{k, c, us, ud, uv};
             }),
             py::arg("stiffness"), py::arg("dissipation") = 0.0, py::arg("static_friction") = 0.0,
             py::arg("dynamic_friction") = 0.0, py::arg("viscous_friction") = 0.0)
        .def_readwrite("stiffness", &HuntCrossleyMaterial::stiffness)
        .def_readwrite("dissipation", &HuntCrossleyMaterial::dissipation)
        .def_readwrite("static_friction", &HuntCrossleyMaterial::staticFriction)
        .def_readwrite("dynamic_friction", &HuntCrossleyMaterial::dynamicFriction)
        .def_readwrite("viscous_friction", &HuntCrossleyMaterial::viscousFriction);
    py::class_<HuntCrossleyParameters>(
        m, "HuntCrossleyParameters",
        "Materials of the sphere and the half-space, transition velocity [m/s].")
        .def(py::init<>())
        .def_readwrite("sphere", &HuntCrossleyParameters::sphere)
        .def_readwrite("half_space", &HuntCrossleyParameters::halfSpace)
        .def_readwrite("transition_velocity", &HuntCrossleyParameters::transitionVelocity);
    py::class_<SmoothSphereHalfSpaceParameters>(
        m, "SmoothSphereHalfSpaceParameters",
        "OpenSim SmoothSphereHalfSpaceForce parameters (its defaults).")
        .def(py::init<>())
        .def_readwrite("stiffness", &SmoothSphereHalfSpaceParameters::stiffness)
        .def_readwrite("dissipation", &SmoothSphereHalfSpaceParameters::dissipation)
        .def_readwrite("static_friction", &SmoothSphereHalfSpaceParameters::staticFriction)
        .def_readwrite("dynamic_friction", &SmoothSphereHalfSpaceParameters::dynamicFriction)
        .def_readwrite("viscous_friction", &SmoothSphereHalfSpaceParameters::viscousFriction)
        .def_readwrite("transition_velocity", &SmoothSphereHalfSpaceParameters::transitionVelocity)
        .def_readwrite("derivative_smoothing",
                       &SmoothSphereHalfSpaceParameters::constantContactForce)
        .def_readwrite("hertz_smoothing", &SmoothSphereHalfSpaceParameters::hertzSmoothing)
        .def_readwrite("hunt_crossley_smoothing",
                       &SmoothSphereHalfSpaceParameters::huntCrossleySmoothing);
    py::class_<ContactSphereSpec>(m, "ContactSphereSpec", "A contact sphere fixed to a body.")
        .def(py::init([](std::string name, std::string body, Eigen::Vector3d loc, double radius) {
                 ContactSphereSpec s;
                 s.name = std::move(name);
                 s.body = std::move(body);
                 s.location = loc;
                 s.radius = radius;
                 return s;
             }),
             py::arg("name"), py::arg("body"), py::arg("location"), py::arg("radius"))
        .def_readwrite("name", &ContactSphereSpec::name)
        .def_readwrite("body", &ContactSphereSpec::body)
        .def_readwrite("location", &ContactSphereSpec::location)
        .def_readwrite("radius", &ContactSphereSpec::radius);
    py::class_<ContactHalfSpaceSpec>(
        m, "ContactHalfSpaceSpec",
        "A contact half-space: x > 0 of a frame on a body (outward normal -x).")
        .def(py::init([](std::string name, std::string body, Eigen::Vector3d loc,
                         Eigen::Vector3d ori, bool onSurface) {
                 ContactHalfSpaceSpec h;
                 h.name = std::move(name);
                 h.body = std::move(body);
                 h.location = loc;
                 h.orientation = ori;
                 h.onSupportSurface = onSurface;
                 return h;
             }),
             py::arg("name"), py::arg("body") = "ground",
             py::arg("location") = Eigen::Vector3d::Zero().eval(),
             py::arg("orientation") = Eigen::Vector3d(0, 0, -M_PI / 2),
             py::arg("on_support_surface") = false,
             "Default orientation (0, 0, -pi/2) makes the ground plane y = 0 with normal +y.")
        .def_readwrite("name", &ContactHalfSpaceSpec::name)
        .def_readwrite("body", &ContactHalfSpaceSpec::body)
        .def_readwrite("location", &ContactHalfSpaceSpec::location)
        .def_readwrite("orientation", &ContactHalfSpaceSpec::orientation)
        .def_readwrite("on_support_surface", &ContactHalfSpaceSpec::onSupportSurface);
    py::class_<ContactForceSpec>(m, "ContactForceSpec", "A sphere-half-space force element.")
        .def(py::init([](std::string name, std::string model, std::string sphere, std::string hs,
                         std::string group) {
                 ContactForceSpec f;
                 f.name = std::move(name);
                 if (model == "HuntCrossleyForce")
                     f.model = ContactForceModel::HuntCrossley;
                 else if (model == "SmoothSphereHalfSpaceForce")
                     f.model = ContactForceModel::SmoothSphereHalfSpace;
                 else
                     fail(
                         "ContactForceSpec: model must be 'HuntCrossleyForce' or "
                         "'SmoothSphereHalfSpaceForce', got '",
                         model, "'");
                 f.sphere = std::move(sphere);
                 f.halfSpace = std::move(hs);
                 f.group = std::move(group);
                 return f;
             }),
             py::arg("name"), py::arg("model") = "HuntCrossleyForce", py::arg("sphere") = "",
             py::arg("half_space") = "", py::arg("group") = "")
        .def_readwrite("name", &ContactForceSpec::name)
        .def_property_readonly("model",
                               [](const ContactForceSpec& f) {
                                   return f.model == ContactForceModel::HuntCrossley
                                              ? "HuntCrossleyForce"
                                              : "SmoothSphereHalfSpaceForce";
                               })
        .def_readwrite("sphere", &ContactForceSpec::sphere)
        .def_readwrite("half_space", &ContactForceSpec::halfSpace)
        .def_readwrite("hunt_crossley", &ContactForceSpec::huntCrossley)
        .def_readwrite("smooth", &ContactForceSpec::smooth)
        .def_readwrite("group", &ContactForceSpec::group);
    py::class_<ContactSpec>(m, "ContactSpec",
                            "Contact spheres, half-spaces and force elements of a model.")
        .def(py::init<>())
        .def_readwrite("spheres", &ContactSpec::spheres)
        .def_readwrite("half_spaces", &ContactSpec::halfSpaces)
        .def_readwrite("forces", &ContactSpec::forces);
    m.def("read_contact_spec", &readContactSpec, py::arg("spec"),
          "Contact geometry and HuntCrossleyForce / SmoothSphereHalfSpaceForce elements of a "
          "ModelSpec.");
    py::class_<FootSpheresPlacement>(m, "FootSpheresPlacement",
                                     "Where five contact spheres go under a foot.")
        .def(py::init<>())
        .def_readwrite("calcaneus", &FootSpheresPlacement::calcaneus)
        .def_readwrite("toes", &FootSpheresPlacement::toes)
        .def_readwrite("toes_origin", &FootSpheresPlacement::toesOrigin)
        .def_readwrite("foot_length", &FootSpheresPlacement::footLength)
        .def_readwrite("foot_width", &FootSpheresPlacement::footWidth)
        .def_readwrite("heel_offset", &FootSpheresPlacement::heelOffset)
        .def_readwrite("sole_height", &FootSpheresPlacement::soleHeight)
        .def_readwrite("radius", &FootSpheresPlacement::radius)
        .def_readwrite("right", &FootSpheresPlacement::right);
    m.def(
        "add_foot_contact_spheres",
        [](ContactSpec& c, const FootSpheresPlacement& p, const std::string& prefix,
           const std::string& hs, const ContactForceSpec& f,
           const std::string& group) { addFootContactSpheres(c, p, prefix, hs, f, group); },
        py::arg("contact"), py::arg("placement"), py::arg("prefix"), py::arg("half_space"),
        py::arg("force"), py::arg("group"),
        "Adds five spheres and forces under one foot to `contact` (in place).");

    py::class_<TrapezoidalTranslation>(
        m, "TrapezoidalTranslation",
        "Point-to-point translation with a trapezoidal velocity profile.")
        .def(py::init([](double d, double v, double a, Eigen::Vector3d dir, double t0) {
                 return TrapezoidalTranslation{d, v, a, dir, t0};
             }),
             py::arg("distance") = 0.0, py::arg("peak_speed") = 0.4, py::arg("acceleration") = 5.0,
             py::arg("direction") = Eigen::Vector3d::UnitX().eval(), py::arg("onset_time") = 0.0)
        .def_readwrite("distance", &TrapezoidalTranslation::distance)
        .def_readwrite("peak_speed", &TrapezoidalTranslation::peakSpeed)
        .def_readwrite("acceleration", &TrapezoidalTranslation::acceleration)
        .def_readwrite("direction", &TrapezoidalTranslation::direction)
        .def_readwrite("onset_time", &TrapezoidalTranslation::onsetTime);
    py::class_<SupportSurface>(m, "SupportSurface",
                               "A support surface translating on a prescribed trajectory.")
        .def(py::init<>())
        .def(py::init<const TrapezoidalTranslation&>(), py::arg("motion"))
        .def(
            "kinematics",
            [](const SupportSurface& s, double t) {
                const SupportSurfaceKinematics k = s.calcKinematics(t);
                return py::make_tuple(Vec(k.position), Vec(k.velocity), Vec(k.acceleration));
            },
            py::arg("t"), "(position, velocity, acceleration) in ground at time t [s].")
        .def_property_readonly("end_time", &SupportSurface::endTime)
        .def_property_readonly("reached_speed", &SupportSurface::reachedSpeed);

    py::class_<ContactSet, std::shared_ptr<ContactSet>>(m, "ContactSet",
                                                        "A ContactSpec resolved against a Model.")
        .def(
            py::init([](const PyModel& pm, const ContactSpec& spec, const SupportSurface& surface) {
                return std::make_shared<ContactSet>(pm.M(), spec, surface);
            }),
            py::arg("model"), py::arg("spec"),
            py::arg_v("support_surface", SupportSurface(), "SupportSurface()"))
        .def_property_readonly("force_names", &ContactSet::forceNames)
        .def_property_readonly("group_names", &ContactSet::groupNames)
        .def_property_readonly("num_forces", &ContactSet::numForces)
        .def("sphere_body", &ContactSet::sphereBody, py::arg("force"))
        .def(
            "compute",
            [](const ContactSet& cs, PyModel& pm, const Vec& q, const Vec& u, double t) {
                pm.state(q, u);
                ContactData d = cs.makeData();
                BodyForces f = BodyForces::Zero(pm.M().numBodies(), 6);
                cs.computeForces(pm.M(), pm.D(), t, d, &f);
                const int n = cs.numForces();
                Eigen::MatrixXd force(n, 3), point(n, 3);
                Eigen::VectorXd depth(n), energy(n);
                for (int i = 0; i < n; ++i) {
                    force.row(i) = d.contacts[i].force.transpose();
                    point.row(i) = d.contacts[i].point.transpose();
                    depth[i] = d.contacts[i].depth;
                    energy[i] = d.contacts[i].potentialEnergy;
                }
                py::dict out;
                out["body_forces"] = f;
                out["force"] = force;
                out["point"] = point;
                out["depth"] = depth;
                out["potential_energy"] = energy;
                out["group_force"] = d.groupForce;
                out["group_moment"] = d.groupMoment;
                out["group_cop"] = d.groupCenterOfPressure;
                return out;
            },
            py::arg("model"), py::arg("q"), py::arg("u"), py::arg("t") = 0.0,
            "Contact outputs at (q, u, t): body_forces (num_bodies, 6) rows (torque about the body "
            "origin; "
            "force) in ground; per element force on the sphere, point, depth, potential_energy; "
            "per group "
            "force, moment about the ground origin and center of pressure.");
}

}  // namespace

void bindContact(py::module_& m) {
    py::class_<ExternalForceSpec>(m, "ExternalForceSpec",
                                  "One ExternalForce of an ExternalLoads file.")
        .def_readonly("name", &ExternalForceSpec::name)
        .def_readonly("applied_to_body", &ExternalForceSpec::appliedToBody)
        .def_readonly("force_expressed_in", &ExternalForceSpec::forceExpressedIn)
        .def_readonly("point_expressed_in", &ExternalForceSpec::pointExpressedIn)
        .def_readonly("force_identifier", &ExternalForceSpec::forceIdentifier)
        .def_readonly("point_identifier", &ExternalForceSpec::pointIdentifier)
        .def_readonly("torque_identifier", &ExternalForceSpec::torqueIdentifier)
        .def_readonly("disabled", &ExternalForceSpec::disabled);
    py::class_<ExternalLoadsSpec>(m, "ExternalLoadsSpec", "An OpenSim ExternalLoads .xml.")
        .def_readonly("name", &ExternalLoadsSpec::name)
        .def_readonly("source_file", &ExternalLoadsSpec::sourceFile)
        .def_readonly("data_file", &ExternalLoadsSpec::dataFile)
        .def_readonly("resolved_data_file", &ExternalLoadsSpec::resolvedDataFile)
        .def_readonly("lowpass_cutoff_for_load_kinematics",
                      &ExternalLoadsSpec::lowpassCutoffForLoadKinematics)
        .def_readonly("forces", &ExternalLoadsSpec::forces);
    m.def("read_external_loads", &readExternalLoads, py::arg("path"),
          "Reads an ExternalLoads .xml; ValueError names file, line and element.");

    py::class_<ExternalLoads>(
        m, "ExternalLoads",
        "Measured loads resolved against a model: body forces at any time, "
        "from natural cubic splines through the data (as OpenSim's GCVSpline).")
        .def(
            py::init([](const PyModel& pm, const ExternalLoadsSpec& spec,
                        const TimeSeriesTable& data) { return ExternalLoads(pm.M(), spec, data); }),
            py::arg("model"), py::arg("spec"), py::arg("data"))
        .def_property_readonly("num_forces", &ExternalLoads::numForces)
        .def(
            "body_forces",
            [](const ExternalLoads& el, PyModel& pm, const Eigen::VectorXd& q, double t) {
                pm.pose(q);
                BodyForces f = BodyForces::Zero(pm.M().numBodies(), 6);
                el.addBodyForces(pm.M(), pm.D(), t, f);
                return f;
            },
            py::arg("model"), py::arg("q"), py::arg("t"),
            "(num_bodies, 6) rows (torque, force) in ground at each body origin, at time t [s] "
            "and pose q; pass to Model.inverse_dynamics(..., body_forces=...).");

    bindContactModels(m);
}
