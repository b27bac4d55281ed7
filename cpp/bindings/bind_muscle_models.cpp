// Bindings for the Hill-type muscle models (muscle/thelen2003, millard2012, degroote2016):
// MuscleSet with batched fiber-tendon equilibrium, muscle states and activation derivatives.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "neuromech/muscle/degroote2016.hpp"
#include "neuromech/muscle/millard2012.hpp"
#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/muscle/muscle_reader.hpp"
#include "neuromech/muscle/thelen2003.hpp"
#include "py_model.hpp"

namespace py = pybind11;
using namespace neuromech;
using neuromech::py_bindings::PyModel;

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The fields of MuscleState returned to Python, by key.
const std::vector<std::pair<const char*, double MuscleState::*>>& stateFields() {
    static const std::vector<std::pair<const char*, double MuscleState::*>> f = {
        {"activation", &MuscleState::activation},
        {"fiber_length", &MuscleState::fiberLength},
        {"normalized_fiber_length", &MuscleState::normFiberLength},
        {"pennation_angle", &MuscleState::pennationAngle},
        {"fiber_length_along_tendon", &MuscleState::fiberLengthAlongTendon},
        {"tendon_length", &MuscleState::tendonLength},
        {"normalized_tendon_length", &MuscleState::normTendonLength},
        {"fiber_velocity", &MuscleState::fiberVelocity},
        {"normalized_fiber_velocity", &MuscleState::normFiberVelocity},
        {"fiber_velocity_along_tendon", &MuscleState::fiberVelocityAlongTendon},
        {"pennation_angular_velocity", &MuscleState::pennationAngularVelocity},
        {"tendon_velocity", &MuscleState::tendonVelocity},
        {"active_force_length_multiplier", &MuscleState::activeForceLengthMultiplier},
        {"passive_force_multiplier", &MuscleState::passiveForceMultiplier},
        {"force_velocity_multiplier", &MuscleState::forceVelocityMultiplier},
        {"normalized_tendon_force", &MuscleState::normTendonForce},
        {"active_fiber_force", &MuscleState::activeFiberForce},
        {"passive_fiber_force", &MuscleState::passiveFiberForce},
        {"fiber_damping_force", &MuscleState::fiberDampingForce},
        {"fiber_force", &MuscleState::fiberForce},
        {"fiber_force_along_tendon", &MuscleState::fiberForceAlongTendon},
        {"tendon_force", &MuscleState::tendonForce},
    };
    return f;
}

// Accepts (n,) or (npose, n) arrays; returns them as (npose, n) and whether the input was 1-D.
RowMatrix asBatch(const Array& a, const char* what, int n, bool& oneD, long& npose) {
    if (a.ndim() == 1) {
        checkSize(what, static_cast<long>(a.shape(0)), n);
        if (npose >= 0 && (!oneD || npose != 1))
            fail(what, " has shape (", a.shape(0), ",) but the other inputs are 2-D");
        oneD = true;
        npose = 1;
        RowMatrix m(1, n);
        for (int j = 0; j < n; ++j) m(0, j) = a.at(j);
        return m;
    }
    if (a.ndim() == 2) {
        if (a.shape(1) != n)
            fail(what, " has shape (", a.shape(0), ", ", a.shape(1), ") but there are ", n,
                 " muscles");
        if (npose >= 0 && (oneD || npose != a.shape(0)))
            fail(what, " has ", a.shape(0), " rows but the other inputs have ", npose);
        oneD = false;
        npose = a.shape(0);
        RowMatrix m(a.shape(0), n);
        for (long i = 0; i < a.shape(0); ++i)
            for (int j = 0; j < n; ++j) m(i, j) = a.at(i, j);
        return m;
    }
    fail(what, " must be 1-D (one value per muscle) or 2-D (poses x muscles), found ", a.ndim(),
         "-D");
}

py::object shaped(const RowMatrix& m, bool oneD) {
    if (oneD) return py::cast(Eigen::VectorXd(m.row(0).transpose()));
    return py::cast(m);
}

// The batched inputs of one call: per-muscle arrays in names order, all 1-D (one pose) or all
// 2-D (poses x muscles); outputs take the same shape.
struct MuscleBatch {
    explicit MuscleBatch(const MuscleSet& ms) : n(ms.size()) {}
    RowMatrix input(const Array& a, const char* what) { return asBatch(a, what, n, oneD, npose); }
    py::object output(const RowMatrix& m) const { return shaped(m, oneD); }
    int n;
    bool oneD = false;
    long npose = -1;
};

// The MTU inputs of equilibrium and state: lengths [m], lengthening speeds [m/s], activations.
struct MtuBatch : MuscleBatch {
    MtuBatch(const MuscleSet& ms, const Array& lengths, const Array& speeds,
             const Array& activations)
        : MuscleBatch(ms),
          L(input(lengths, "lengths")),
          V(input(speeds, "speeds")),
          A(input(activations, "activations")) {}
    RowMatrix L, V, A;
};

py::dict stateDict(const std::vector<MuscleState>& states, long npose, int n, bool oneD) {
    py::dict d;
    for (const auto& [key, field] : stateFields()) {
        RowMatrix m(npose, n);
        for (long k = 0; k < npose; ++k)
            for (int i = 0; i < n; ++i) m(k, i) = states[k * n + i].*field;
        d[key] = shaped(m, oneD);
    }
    RowMatrix clamped(npose, n);
    for (long k = 0; k < npose; ++k)
        for (int i = 0; i < n; ++i) clamped(k, i) = states[k * n + i].fiberClamped ? 1.0 : 0.0;
    d["fiber_clamped"] = shaped(clamped, oneD);
    return d;
}

// The number properties of `props` (as readMuscleXml reads them) into d, by OpenSim name.
void addNumbers(py::dict& d, const MuscleSpec& s, const std::vector<MuscleNumberProperty>& props) {
    for (const MuscleNumberProperty& p : props) d[p.name] = s.*p.field;
}

py::dict parameters(const MuscleSpec& s) {
    py::dict d;
    d["name"] = s.name;
    d["type"] = s.type;
    d["line"] = s.line;
    d["applies_force"] = s.appliesForce;
    d["max_isometric_force"] = s.maxIsometricForce;
    d["optimal_fiber_length"] = s.optimalFiberLength;
    d["tendon_slack_length"] = s.tendonSlackLength;
    d["pennation_angle_at_optimal"] = s.pennationAngleAtOptimal;
    d["max_contraction_velocity"] = s.maxContractionVelocity;
    d["ignore_tendon_compliance"] = s.ignoreTendonCompliance;
    d["ignore_activation_dynamics"] = s.ignoreActivationDynamics;
    d["default_activation"] = s.defaultActivation;
    d["activation_time_constant"] = s.activationTimeConstant;
    d["deactivation_time_constant"] = s.deactivationTimeConstant;
    addNumbers(d, s, muscleNumberProperties(s.model));  // the model's own number properties
    switch (s.model) {
        case MuscleModel::Thelen2003:
            break;
        case MuscleModel::Millard2012Equilibrium:
            for (const char* curve : {"ActiveForceLengthCurve", "ForceVelocityCurve"}) {
                py::dict c;
                addNumbers(c, s, muscleNumberProperties(s.model, curve));
                d[curve] = c;
            }
            d["FiberForceLengthCurve"] = py::dict(
                py::arg("strain_at_zero_force") = s.fiberForceLengthStrainAtZeroForce,
                py::arg("strain_at_one_norm_force") = s.fiberForceLengthStrainAtOneNormForce,
                py::arg("stiffness_at_low_force") = s.fiberForceLengthStiffnessAtLowForce,
                py::arg("stiffness_at_one_norm_force") = s.fiberForceLengthStiffnessAtOneNormForce,
                py::arg("curviness") = s.fiberForceLengthCurviness);
            d["TendonForceLengthCurve"] = py::dict(
                py::arg("strain_at_one_norm_force") = s.tendonStrainAtOneNormForce,
                py::arg("stiffness_at_one_norm_force") = s.tendonForceLengthStiffnessAtOneNormForce,
                py::arg("norm_force_at_toe_end") = s.tendonForceLengthNormForceAtToeEnd,
                py::arg("curviness") = s.tendonForceLengthCurviness);
            break;
        case MuscleModel::DeGrooteFregly2016:
            d["ignore_passive_fiber_force"] = s.ignorePassiveFiberForce;
            d["tendon_compliance_dynamics_mode"] = s.tendonComplianceDynamicsMode;
            d["activation_dynamics_smoothing"] = s.activationDynamicsSmoothing;
            break;
    }
    return d;
}

int muscleIndex(const MuscleSet& ms, const py::object& which) {
    if (py::isinstance<py::str>(which)) return ms.index(which.cast<std::string>());
    const int i = which.cast<int>();
    if (i < 0 || i >= ms.size())
        failIndex("muscle index ", i, " out of range [0, ", ms.size(), ")");
    return i;
}

}  // namespace

void bindMuscleModels(py::module_& m) {
    py::class_<MuscleSet>(m, "MuscleSet", R"doc(
The Hill-type muscles of a model (Thelen2003Muscle, Millard2012EquilibriumMuscle,
DeGrooteFregly2016Muscle), read from the .osim with OpenSim 4.6's defaults and compiled once.

Inputs of the batched methods are per muscle, in ``names`` order: 1-D arrays (one value per
muscle) or 2-D arrays (poses x muscles); outputs have the same shape. SI units: lengths [m],
speeds [m/s] (positive lengthening), forces [N], angles [rad]; activations and excitations are
dimensionless. MTU lengths and speeds are the path's (e.g. ``PathSet(model).lengths(model, q)``,
matched by name).

Raises ValueError naming the file, line and muscle for unusable parameters (e.g. a negative
optimal fiber length) or an unsupported muscle class.
)doc")
        .def(py::init([](const PyModel& pm) { return MuscleSet(pm.M().spec()); }), py::arg("model"),
             "Reads the muscles of a built Model.")
        .def(py::init([](const ModelSpec& spec) { return MuscleSet(spec); }), py::arg("spec"),
             "Reads the muscles of a ModelSpec.")
        .def_property_readonly("names", &MuscleSet::names, "Muscle names, in file order.")
        .def_property_readonly(
            "types",
            [](const MuscleSet& ms) {
                std::vector<std::string> t;
                for (int i = 0; i < ms.size(); ++i) t.push_back(ms.spec(i).type);
                return t;
            },
            "OpenSim class of each muscle.")
        .def("__len__", &MuscleSet::size)
        .def("index", &MuscleSet::index, py::arg("name"),
             "Index of a muscle; IndexError if absent.")
        .def(
            "parameters",
            [](const MuscleSet& ms, const py::object& w) {
                return parameters(ms.spec(muscleIndex(ms, w)));
            },
            py::arg("muscle"),
            "The parameters in use (OpenSim property names) of a muscle given by name or index.")
        .def(
            "minimum_fiber_length",
            [](const MuscleSet& ms, const py::object& w) {
                return ms.minimumFiberLength(muscleIndex(ms, w));
            },
            py::arg("muscle"), "Smallest fiber length the model allows [m].")
        .def(
            "equilibrium",
            [](const MuscleSet& ms, const Array& lengths, const Array& speeds,
               const Array& activations, bool millardSolveForVelocity) {
                MtuBatch batch(ms, lengths, speeds, activations);
                const RowMatrix &L = batch.L, &V = batch.V, &A = batch.A;
                const int n = batch.n;
                const long npose = batch.npose;
                EquilibriumOptions opt;
                opt.millardSolveForVelocity = millardSolveForVelocity;
                std::vector<MuscleState> states(npose * n);
                RowMatrix status(npose, n), iters(npose, n), resid(npose, n), fiberState(npose, n);
                std::vector<std::tuple<long, int, std::string>> failures;
                {
                    py::gil_scoped_release release;
                    for (long k = 0; k < npose; ++k)
                        for (int i = 0; i < n; ++i) {
                            EquilibriumResult r = ms.equilibrium(i, A(k, i), L(k, i), V(k, i), opt);
                            states[k * n + i] = r.state;
                            status(k, i) = static_cast<double>(r.status);
                            iters(k, i) = r.iterations;
                            resid(k, i) = r.residual;
                            fiberState(k, i) = r.fiberStateValue;
                            if (r.status == EquilibriumStatus::Failed)
                                failures.emplace_back(k, i, r.message);
                        }
                }
                py::dict d = stateDict(states, npose, n, batch.oneD);
                d["fiber_state"] = batch.output(fiberState);
                d["status"] = batch.output(status).attr("astype")("int32");
                d["iterations"] = batch.output(iters).attr("astype")("int32");
                d["residual"] = batch.output(resid);
                py::list messages;
                for (const auto& [k, i, msg] : failures) messages.append(py::make_tuple(k, i, msg));
                d["failures"] = messages;
                return d;
            },
            py::arg("lengths"), py::arg("speeds"), py::arg("activations"),
            py::arg("millard_solve_for_velocity") = false,
            R"doc(Fiber-tendon equilibrium at given activations, MTU lengths and lengthening speeds.

OpenSim semantics (Model.equilibrateMuscles, then realizing the state to Dynamics):
Thelen2003Muscle solves with the MTU speed shared between fiber and tendon by stiffness;
Millard2012EquilibriumMuscle solves statically (zero fiber velocity; OpenSim 4.6 does so even
for computeFiberEquilibrium(s, True)), then its fiber velocity follows from the damped force
balance (``millard_solve_for_velocity=True``: the stiffness-shared velocity branch OpenSim never
reaches; not OpenSim's numbers);
DeGrooteFregly2016Muscle bisects the normalized tendon force with zero tendon velocity. Rigid
tendons need no solve. Activations are clamped as each model does (Thelen and Millard to
[minimum_activation, 1]).

Returns a dict of arrays shaped like the inputs: ``fiber_length``, ``pennation_angle``,
``fiber_velocity``, ``active_fiber_force``, ``passive_fiber_force`` (elastic + damping),
``fiber_damping_force``, ``fiber_force``, ``tendon_force``, ``tendon_length``,
``tendon_velocity``, the normalized quantities and curve multipliers, ``activation`` (as used),
``fiber_clamped``, ``fiber_state`` (the state variable: fiber length [m], or normalized tendon
force for De Groote; NaN for a rigid tendon), ``status`` (0 converged, 1 fiber at its lower
bound, 2 rigid tendon, 3 failed: NaN values), ``iterations``, ``residual`` [N] and ``failures``
(a list of (pose, muscle, message)).)doc")
        .def(
            "state",
            [](const MuscleSet& ms, const Array& lengths, const Array& speeds,
               const Array& activations, const Array& fiberStates) {
                MtuBatch batch(ms, lengths, speeds, activations);
                const RowMatrix &L = batch.L, &V = batch.V, &A = batch.A;
                const int n = batch.n;
                const long npose = batch.npose;
                const RowMatrix X = batch.input(fiberStates, "fiber_states");
                std::vector<MuscleState> states(npose * n);
                {
                    py::gil_scoped_release release;
                    for (long k = 0; k < npose; ++k)
                        for (int i = 0; i < n; ++i)
                            states[k * n + i] = ms.state(i, A(k, i), L(k, i), V(k, i), X(k, i));
                }
                return stateDict(states, npose, n, batch.oneD);
            },
            py::arg("lengths"), py::arg("speeds"), py::arg("activations"), py::arg("fiber_states"),
            R"doc(The muscles at given fiber states (fiber length [m] for Thelen and Millard,
normalized tendon force for De Groote; ignored for rigid tendons), as OpenSim reports a state
realized to Dynamics. The fiber velocity is the model's state derivative. Same keys as
``equilibrium`` without the solver fields. ValueError when a model cannot evaluate a state.)doc")
        .def(
            "activation_derivative",
            [](const MuscleSet& ms, const Array& excitations, const Array& activations) {
                MuscleBatch batch(ms);
                const RowMatrix U = batch.input(excitations, "excitations");
                const RowMatrix A = batch.input(activations, "activations");
                RowMatrix D(batch.npose, batch.n);
                for (long k = 0; k < batch.npose; ++k)
                    for (int i = 0; i < batch.n; ++i)
                        D(k, i) = ms.activationDerivative(i, U(k, i), A(k, i));
                return batch.output(D);
            },
            py::arg("excitations"), py::arg("activations"),
            R"doc(da/dt [1/s] at excitations u and activations a (same shape as the inputs).

Thelen2003Muscle and Millard2012EquilibriumMuscle: first-order dynamics with activation-
dependent time constants (Thelen 2003), activation clamped to [minimum_activation, 1];
DeGrooteFregly2016Muscle: tanh-smoothed switch (De Groote et al. 2016). 0 for a muscle that
ignores activation dynamics.)doc");

    m.attr("EQUILIBRIUM_STATUS") =
        py::make_tuple("converged", "fiber_at_lower_bound", "rigid_tendon", "failed");

    // The curves as pure functions, for plotting and tests.
    py::module_ c = m.def_submodule(
        "muscle_curves", "The muscle models' curves as pure functions of normalized quantities.");
    c.def("thelen_active_force_length", py::vectorize(&thelen2003::activeForceLength), py::arg("l"),
          py::arg("kshape_active") = 0.45, "Thelen (2003) f_L(l), l = normalized fiber length.");
    c.def("thelen_passive_force_length", py::vectorize(&thelen2003::passiveForceLength),
          py::arg("l"), py::arg("kshape_passive") = 5.0, py::arg("fmax_muscle_strain") = 0.6,
          "Thelen (2003) f_PE(l).");
    c.def("thelen_tendon_force_length", py::vectorize(&thelen2003::tendonForceLength),
          py::arg("lt"), py::arg("fmax_tendon_strain") = 0.04,
          "Thelen (2003) f_T(l_T), l_T = normalized tendon length.");
    c.def("degroote_active_force_length", py::vectorize(&degroote2016::activeForceLength),
          py::arg("l"), py::arg("width_scale") = 1.0, "De Groote et al. (2016) f_L(l).");
    c.def("degroote_passive_force_length", py::vectorize(&degroote2016::passiveForceLength),
          py::arg("l"), py::arg("strain_at_one_norm_force") = 0.6,
          "De Groote et al. (2016) f_PE(l).");
    c.def("degroote_force_velocity", py::vectorize(&degroote2016::forceVelocity), py::arg("v"),
          "De Groote et al. (2016) f_V(v), v = normalized fiber velocity.");
    c.def("degroote_tendon_force_length", py::vectorize(&degroote2016::tendonForceLength),
          py::arg("lt"), py::arg("strain_at_one_norm_force") = 0.049,
          "De Groote et al. (2016) f_T(l_T).");
    py::class_<millard2012::SmoothSegmentedCurve>(
        c, "SmoothSegmentedCurve", "A quintic-Bezier curve of Millard et al. (2013).")
        .def(
            "value",
            [](const millard2012::SmoothSegmentedCurve& f, const Array& x) {
                Array y(x.request().shape);
                const double* xp = x.data();
                double* yp = y.mutable_data();
                for (py::ssize_t k = 0; k < x.size(); ++k) yp[k] = f.value(xp[k]);
                return y;
            },
            py::arg("x"))
        .def(
            "derivative",
            [](const millard2012::SmoothSegmentedCurve& f, double x, int order) {
                return f.derivative(x, order);
            },
            py::arg("x"), py::arg("order") = 1);
    c.def(
        "millard_curves",
        [](const MuscleSet& ms, const py::object& w) {
            const int i = muscleIndex(ms, w);
            if (ms.spec(i).model != MuscleModel::Millard2012Equilibrium)
                fail("muscle '", ms.spec(i).name, "' is a ", ms.spec(i).type,
                     ", not a Millard2012EquilibriumMuscle");
            Millard2012Muscle mm(ms.spec(i));
            py::dict d;
            d["active_force_length"] = mm.activeForceLength();
            d["force_velocity"] = mm.forceVelocity();
            d["force_velocity_inverse"] = mm.forceVelocityInverse();
            d["fiber_force_length"] = mm.fiberForceLength();
            d["tendon_force_length"] = mm.tendonForceLength();
            return d;
        },
        py::arg("muscles"), py::arg("muscle"),
        "The five curves in use (after OpenSim's adjustments) of a Millard muscle.");
}
