// Bindings for control/: tasks, operational-space quantities, prioritized and support-consistent
// control (for analysis from Python; the control loop itself stays in C++).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>

#include "neuromech/control/angular_momentum_task.hpp"
#include "neuromech/control/com_task.hpp"
#include "neuromech/control/operational_space.hpp"
#include "neuromech/control/orientation_task.hpp"
#include "neuromech/control/posture_task.hpp"
#include "neuromech/control/prioritized_control.hpp"
#include "neuromech/control/psd_inverse.hpp"
#include "neuromech/control/station_task.hpp"
#include "neuromech/control/support_consistent.hpp"
#include "neuromech/control/support_wrench_limits.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

namespace {
using Vec = Eigen::VectorXd;
using TaskPtr = std::shared_ptr<Task>;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

int coordinate(const PyModel& pm, const py::object& c) {
    if (py::isinstance<py::str>(c)) return pm.M().coordinateIndex(c.cast<std::string>());
    return c.cast<int>();
}

// A controller with its own workspace and the tasks it drives.
template <class C>
struct PyController {
    ModelPtr model;
    std::unique_ptr<Data> data;
    std::vector<TaskPtr> owned;
    std::vector<Task*> tasks;
    std::vector<Vec> xdd;
    std::unique_ptr<C> ctrl;
    PyController(const PyModel& pm, std::vector<TaskPtr> ts)
        : model(pm.model), data(std::make_unique<Data>(*pm.model)), owned(std::move(ts)) {
        for (const TaskPtr& t : owned) {
            if (!t) fail("a task is None");
            if (t->nu() != model->nu())
                fail("task '", t->name(), "' was made for a model with ", t->nu(),
                     " speeds; this model has ", model->nu());
            tasks.push_back(t.get());
            xdd.emplace_back(Vec::Zero(t->dim()));
        }
    }
    std::vector<int> dims() const {
        std::vector<int> d;
        for (const TaskPtr& t : owned) d.push_back(t->dim());
        return d;
    }
    void step(const Vec& q, const Vec& u, const std::vector<Vec>& acc) {
        if (acc.size() != xdd.size())
            fail(acc.size(), " task accelerations given for ", xdd.size(), " tasks");
        for (size_t t = 0; t < acc.size(); ++t) {
            checkSize("task acceleration", acc[t].size(), xdd[t].size());
            xdd[t] = acc[t];
        }
        setState(*model, *data, q, u);
        ctrl->compute(*model, *data, tasks, xdd);
    }
};
using PyPrioritized = PyController<PrioritizedControl>;
using PySupport = PyController<SupportConsistentControl>;

PsdInverseOptions inverseOptions(double tol, double damping) {
    PsdInverseOptions o;
    o.relativeTolerance = tol;
    o.damping = damping;
    return o;
}

py::dict recursionDict(const TaskPriorityRecursion& r) {
    py::list jp, lam, force, rank;
    for (int t = 0; t < r.numTasks(); ++t) {
        jp.append(Eigen::MatrixXd(r.projectedJacobian(t)));
        lam.append(Eigen::MatrixXd(r.lambda(t)));
        force.append(Vec(r.force(t)));
        rank.append(r.rank(t));
    }
    py::dict d;
    d["projected_jacobians"] = jp;
    d["lambdas"] = lam;
    d["forces"] = force;
    d["ranks"] = rank;
    return d;
}

// Median/min time [ns] of one controller step (setState + compute) per pose, in a C++ loop.
template <class P>
py::dict benchSteps(P& p, const RowMat& Q, const RowMat& U, const RowMat& XDD, int repeats) {
    const int np = static_cast<int>(Q.rows());
    int total = 0;
    for (const Vec& x : p.xdd) total += static_cast<int>(x.size());
    if (U.rows() != np || XDD.rows() != np || XDD.cols() != total)
        fail("bench: Q, U, XDD must have one row per pose; XDD ", total, " columns");
    std::vector<Vec> qs, us;
    std::vector<std::vector<Vec>> xs;
    for (int i = 0; i < np; ++i) {
        qs.emplace_back(Q.row(i).transpose());
        us.emplace_back(U.row(i).transpose());
        std::vector<Vec> xi;
        int c = 0;
        for (const Vec& x : p.xdd) {
            xi.emplace_back(XDD.row(i).segment(c, x.size()).transpose());
            c += static_cast<int>(x.size());
        }
        xs.push_back(std::move(xi));
    }
    using Clock = std::chrono::steady_clock;
    std::vector<double> ns;
    double sink = 0;
    for (int r = 0; r < repeats; ++r)
        for (int i = 0; i < np; ++i) {
            const auto t0 = Clock::now();
            setState(*p.model, *p.data, qs[i], us[i]);
            p.ctrl->compute(*p.model, *p.data, p.tasks, xs[i]);
            const auto t1 = Clock::now();
            sink += p.ctrl->torque()[p.model->nu() - 1];
            ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
        }
    std::sort(ns.begin(), ns.end());
    py::dict d;
    d["median_ns"] = ns[ns.size() / 2];
    d["q25_ns"] = ns[ns.size() / 4];
    d["q75_ns"] = ns[(3 * ns.size()) / 4];
    d["min_ns"] = ns.front();
    d["count"] = ns.size();
    d["checksum"] = sink;
    return d;
}
}  // namespace

void bindControl(py::module_& m) {
    py::class_<Task, TaskPtr>(m, "Task",
                              "A control task: position x, velocity J u, Jacobian J [m x nu], "
                              "bias acceleration Jdot u (Khatib 1987 operational space).")
        .def_property_readonly("dim", &Task::dim)
        .def_property_readonly("name", &Task::name)
        .def_property_readonly("position", [](const Task& t) { return Vec(t.position()); })
        .def_property_readonly("velocity", [](const Task& t) { return Vec(t.velocity()); })
        .def_property_readonly("jacobian",
                               [](const Task& t) { return Eigen::MatrixXd(t.jacobian()); })
        .def_property_readonly("jdot_u", [](const Task& t) { return Vec(t.jdotU()); })
        .def(
            "update",
            [](Task& t, PyModel& pm, const Vec& q, const Vec& u) {
                pm.state(q, u);
                t.update(pm.M(), pm.D());
            },
            py::arg("model"), py::arg("q"), py::arg("u"),
            "Refreshes x, xdot, J and Jdot u at (q, u) [rad, m; rad/s, m/s].");
    py::class_<ComTask, Task, std::shared_ptr<ComTask>>(m, "ComTask",
                                                        "Whole-body mass center in ground [m].")
        .def(py::init([](const PyModel& pm) { return std::make_shared<ComTask>(pm.M()); }),
             py::arg("model"));
    py::class_<AngularMomentumTask, Task, std::shared_ptr<AngularMomentumTask>>(
        m, "AngularMomentumTask",
        "Whole-body angular momentum about the mass centre in ground [kg m^2/s] (Orin, Goswami & "
        "Lee 2013): velocity = L = J u, jdot_u = dL/dt at udot = 0 [N m], position = L too.")
        .def(py::init(
                 [](const PyModel& pm) { return std::make_shared<AngularMomentumTask>(pm.M()); }),
             py::arg("model"))
        .def_property_readonly(
            "linear_momentum",
            [](const AngularMomentumTask& t) { return Eigen::Vector3d(t.linearMomentum()); },
            "P = m cdot [kg m/s] at the last update")
        .def_property_readonly(
            "center_of_mass",
            [](const AngularMomentumTask& t) { return Eigen::Vector3d(t.centerOfMass()); },
            "mass centre c [m] at the last update");
    py::class_<StationTask, Task, std::shared_ptr<StationTask>>(
        m, "StationTask", "A point fixed on a body (body frame [m]); position in ground [m].")
        .def(py::init([](const PyModel& pm, const py::object& body, const Eigen::Vector3d& s) {
                 return std::make_shared<StationTask>(pm.M(), pm.body(body), s);
             }),
             py::arg("model"), py::arg("body"), py::arg("station"))
        .def_property_readonly("body", &StationTask::body)
        .def_property_readonly("station",
                               [](const StationTask& t) { return Eigen::Vector3d(t.station()); });
    py::class_<OrientationTask, Task, std::shared_ptr<OrientationTask>>(
        m, "OrientationTask",
        "A body frame's orientation: x = rotation vector of R_GB [rad], velocity = angular "
        "velocity in "
        "ground [rad/s].")
        .def(py::init([](const PyModel& pm, const py::object& body) {
                 return std::make_shared<OrientationTask>(pm.M(), pm.body(body));
             }),
             py::arg("model"), py::arg("body"))
        .def_property_readonly("body", &OrientationTask::body)
        .def_property_readonly(
            "rotation", [](const OrientationTask& t) { return Eigen::Matrix3d(t.rotation()); });
    py::class_<PostureTask, Task, std::shared_ptr<PostureTask>>(
        m, "PostureTask", "A subset of the coordinates q [rad, m].")
        .def(py::init([](const PyModel& pm, const std::vector<py::object>& coords) {
                 std::vector<int> idx;
                 for (const py::object& c : coords) idx.push_back(coordinate(pm, c));
                 return std::make_shared<PostureTask>(pm.M(), idx);
             }),
             py::arg("model"), py::arg("coordinates"))
        .def_property_readonly("coordinates", &PostureTask::coordinates);

    m.def(
        "orientation_error",
        [](const Eigen::Matrix3d& Rd, const Eigen::Matrix3d& R) {
            return Eigen::Vector3d(orientationError(Rd, R));
        },
        py::arg("r_desired"), py::arg("r"), "Rotation vector [rad, ground] of R_desired R^T.");
    m.def(
        "psd_inverse",
        [](const Eigen::MatrixXd& A, double tol, double damping) {
            PsdInverse inv(static_cast<int>(A.rows()));
            Eigen::MatrixXd out(A.rows(), A.cols());
            const int rank = inv.compute(A, out, inverseOptions(tol, damping));
            return py::make_tuple(out, rank);
        },
        py::arg("a"), py::arg("tolerance") = 1e-10, py::arg("damping") = 0.0,
        "(inverse, rank) of a symmetric PSD matrix: exact inverse, Moore-Penrose pseudo-inverse "
        "when singular, or (A + damping^2 I)^-1 when singular and damping > 0.");
    m.def(
        "operational_space",
        [](PyModel& pm, const Vec& q, const Vec& u, const Task& task, double tol, double damping) {
            Task& t = const_cast<Task&>(task);
            pm.state(q, u);
            computeControlDynamics(pm.M(), pm.D());
            t.update(pm.M(), pm.D());
            OperationalSpaceData os(pm.M(), t.dim());
            computeOperationalSpace(pm.M(), pm.D(), t, os, inverseOptions(tol, damping));
            py::dict d;
            d["lambda"] = os.lambda;
            d["jbar"] = os.jbar;
            d["mu"] = os.mu;
            d["p"] = os.p;
            d["nullspace"] = os.nullspace;
            d["rank"] = os.rank;
            d["jacobian"] = Eigen::MatrixXd(t.jacobian());
            d["jdot_u"] = Vec(t.jdotU());
            return d;
        },
        py::arg("model"), py::arg("q"), py::arg("u"), py::arg("task"), py::arg("tolerance") = 1e-10,
        py::arg("damping") = 0.0,
        "Khatib's operational-space quantities of a task at (q, u): dict with lambda, jbar, mu, p, "
        "nullspace (N = I - Jbar J), rank, jacobian, jdot_u.");

    py::class_<PyPrioritized>(
        m, "PrioritizedControl",
        "Prioritized operational-space control with every DoF actuated "
        "(Sentis & Khatib 2005); tasks[0] is the highest priority by default.")
        .def(
            py::init([](const PyModel& pm, std::vector<TaskPtr> tasks, double tol, double damping) {
                auto p = std::make_unique<PyPrioritized>(pm, std::move(tasks));
                p->ctrl = std::make_unique<PrioritizedControl>(*p->model, p->dims(),
                                                               inverseOptions(tol, damping));
                return p;
            }),
            py::arg("model"), py::arg("tasks"), py::arg("tolerance") = 1e-10,
            py::arg("damping") = 0.0)
        .def_property(
            "priority_order", [](const PyPrioritized& p) { return p.ctrl->priorityOrder(); },
            [](PyPrioritized& p, const std::vector<int>& o) { p.ctrl->setPriorityOrder(o); },
            "Task indices from the highest priority down.")
        .def(
            "compute",
            [](PyPrioritized& p, const Vec& q, const Vec& u, const std::vector<Vec>& xdd) {
                p.step(q, u, xdd);
                return Vec(p.ctrl->torque());
            },
            py::arg("q"), py::arg("u"), py::arg("xdd"),
            "Generalized forces [nu] that give the desired task accelerations in priority order.")
        .def_property_readonly("torque",
                               [](const PyPrioritized& p) { return Vec(p.ctrl->torque()); })
        .def_property_readonly("accelerations",
                               [](const PyPrioritized& p) { return Vec(p.ctrl->accelerations()); })
        .def_property_readonly(
            "recursion", [](const PyPrioritized& p) { return recursionDict(p.ctrl->recursion()); },
            "Per task: projected Jacobians, inertias, forces, ranks.");

    m.def(
        "floating_base_dofs", [](const PyModel& pm) { return floatingBaseDofs(pm.M()); },
        py::arg("model"),
        "u indices of the joints attached to ground (the pelvis' 6 in gait2392).");
    py::class_<PySupport>(
        m, "SupportConsistentControl",
        "Support-consistent prioritized whole-body control (Sentis 2007; Sentis, "
        "Park & Khatib 2010): contact points held still, unactuated floating base.")
        .def(py::init([](const PyModel& pm,
                         const std::vector<std::pair<py::object, Eigen::Vector3d>>& contacts,
                         std::vector<TaskPtr> tasks,
                         std::optional<std::vector<py::object>> unactuated, double tol,
                         double damping) {
                 auto p = std::make_unique<PySupport>(pm, std::move(tasks));
                 std::vector<ContactPoint> cps;
                 for (const auto& c : contacts) cps.push_back({pm.body(c.first), c.second});
                 std::vector<int> un;
                 if (unactuated)
                     for (const py::object& c : *unactuated) un.push_back(coordinate(pm, c));
                 else
                     un = floatingBaseDofs(pm.M());
                 p->ctrl = std::make_unique<SupportConsistentControl>(*p->model, cps, p->dims(), un,
                                                                      inverseOptions(tol, damping));
                 return p;
             }),
             py::arg("model"), py::arg("contacts"), py::arg("tasks"),
             py::arg("unactuated") = py::none(), py::arg("tolerance") = 1e-10,
             py::arg("damping") = 0.0,
             "contacts: (body, station [m, body frame]) pairs; unactuated: coordinate names or "
             "indices (default: the floating base).")
        .def_property(
            "priority_order", [](const PySupport& p) { return p.ctrl->priorityOrder(); },
            [](PySupport& p, const std::vector<int>& o) { p.ctrl->setPriorityOrder(o); })
        .def(
            "set_contact_active",
            [](PySupport& p, const std::vector<bool>& a) { p.ctrl->setContactActive(a); },
            py::arg("active"), "Which contact points are in contact (one flag per point).")
        .def(
            "compute",
            [](PySupport& p, const Vec& q, const Vec& u, const std::vector<Vec>& xdd) {
                p.step(q, u, xdd);
                return Vec(p.ctrl->torque());
            },
            py::arg("q"), py::arg("u"), py::arg("xdd"),
            "Generalized forces [nu], zero on the unactuated DoF.")
        .def(
            "limit_support",
            [](const PySupport& p, std::vector<double> weights, double friction, double minLoad) {
                // Unilateral friction limits on the last compute's solution (SupportWrenchLimits).
                SupportWrenchLimitSettings ls;
                ls.friction = friction;
                ls.minLoad = minLoad;
                ls.taskWeights = std::move(weights);
                const std::vector<int>& act = p.ctrl->actuated();
                std::vector<int> un;
                for (int i = 0; i < p.model->nu(); ++i)
                    if (std::find(act.begin(), act.end(), i) == act.end()) un.push_back(i);
                const int np = static_cast<int>(p.ctrl->contactForces().size() / 3);
                SupportWrenchLimits lim(*p.model, np, static_cast<int>(p.tasks.size()), un, ls);
                lim.compute(*p.model, *p.data, *p.ctrl, p.tasks);
                py::dict d;
                d["limited"] = lim.limited();
                d["torque"] = Vec(lim.torque());
                d["contact_forces"] = Vec(lim.contactForces());
                d["accelerations"] = Vec(lim.accelerations());
                d["task_cost"] = lim.taskCost();
                d["status"] = static_cast<int>(lim.result().status);
                return d;
            },
            py::arg("weights"), py::arg("friction") = 0.6, py::arg("min_load") = 0.0,
            "After compute: the support-consistent solution within the contact points' friction "
            "pyramids (|F_x| + |F_z| <= friction F_y, F_y >= min_load [N], ground y up), the "
            "smallest change of the accelerations by the tasks' errors weighted by `weights` "
            "(one per task). Returns limited (False: the solution already was), torque [nu], "
            "contact_forces [3 per point], accelerations [nu], task_cost, status (0 optimal). "
            "All contact points must be active.")
        .def_property_readonly("torque", [](const PySupport& p) { return Vec(p.ctrl->torque()); })
        .def_property_readonly(
            "contact_forces", [](const PySupport& p) { return Vec(p.ctrl->contactForces()); },
            "Forces on the contact points [N, ground], 3 per point.")
        .def_property_readonly("accelerations",
                               [](const PySupport& p) { return Vec(p.ctrl->accelerations()); })
        .def_property_readonly("actuated", [](const PySupport& p) { return p.ctrl->actuated(); })
        .def_property_readonly(
            "contact_jacobian",
            [](const PySupport& p) { return Eigen::MatrixXd(p.ctrl->contactJacobian()); })
        .def_property_readonly(
            "contact_nullspace",
            [](const PySupport& p) { return Eigen::MatrixXd(p.ctrl->contactNullspace()); })
        .def_property_readonly("phi",
                               [](const PySupport& p) { return Eigen::MatrixXd(p.ctrl->phi()); })
        .def(
            "support_jacobian",
            [](const PySupport& p, int t) {
                if (t < 0 || t >= static_cast<int>(p.owned.size()))
                    failIndex("task index ", t, " out of range");
                return Eigen::MatrixXd(p.ctrl->supportJacobian(t));
            },
            py::arg("task"))
        .def_property_readonly(
            "recursion", [](const PySupport& p) { return recursionDict(p.ctrl->recursion()); });
    m.def("_bench_support_consistent", &benchSteps<PySupport>, py::arg("controller"), py::arg("q"),
          py::arg("u"), py::arg("xdd"), py::arg("repeats"),
          "Times one support-consistent step (setState + compute) per pose in a C++ loop.");
    m.def("_bench_prioritized", &benchSteps<PyPrioritized>, py::arg("controller"), py::arg("q"),
          py::arg("u"), py::arg("xdd"), py::arg("repeats"));
}
