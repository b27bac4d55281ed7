// Benchmark entry point: the multibody kernels timed in a tight C++ loop (no Python in the loop),
// for bench/bench_multibody.py. Each timed call sets the state (q, or q and u) in a Data workspace,
// which runs neuromech's forward kinematics on the Model's RigidBodyTree (positions, or positions
// and velocities), and then computes one quantity, exactly as the Python Model methods do but
// without argument conversion and result copies. Nothing in the loop calls Simbody.
#include <Simbody.h>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/multibody/model.hpp"

namespace py = pybind11;
using namespace neuromech;

namespace {

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Clock = std::chrono::steady_clock;

// Linear-interpolated percentile of sorted samples (numpy's default method).
double percentile(const std::vector<double>& sorted, double p) {
    if (sorted.empty()) return 0.0;
    const double pos = p / 100.0 * static_cast<double>(sorted.size() - 1);
    const size_t lo = static_cast<size_t>(pos);
    const size_t hi = std::min(lo + 1, sorted.size() - 1);
    return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

py::dict summarize(std::vector<double> ns, bool keepSamples) {
    py::dict d;
    std::vector<double> s = ns;
    std::sort(s.begin(), s.end());
    d["median_ns"] = percentile(s, 50);
    d["q25_ns"] = percentile(s, 25);
    d["q75_ns"] = percentile(s, 75);
    d["min_ns"] = s.empty() ? 0.0 : s.front();
    d["count"] = s.size();
    if (keepSamples) d["samples_ns"] = ns;
    return d;
}

py::dict benchMultibody(const py::object& modelOrSpec, const RowMat& Q, const RowMat& U,
                        int repeats, const std::optional<RowMat>& QDD,
                        const std::string& stationBody, bool keepSamples) {
    // The Python Model keeps its C++ model private to bind_multibody.cpp; an identical one is
    // built here from its spec (building is deterministic), with a Data workspace of its own.
    const ModelSpec spec = py::isinstance<ModelSpec>(modelOrSpec)
                               ? modelOrSpec.cast<ModelSpec>()
                               : modelOrSpec.attr("spec").cast<ModelSpec>();
    if (repeats < 1) fail("repeats is ", repeats, "; expected >= 1");
    ModelPtr model;
    std::unique_ptr<Data> data;
    {
        py::gil_scoped_release release;
        model = Model::build(spec);
        data = std::make_unique<Data>(*model);
    }
    const Model& m = *model;
    Data& d = *data;
    const int nq = m.nq(), nu = m.nu();
    const long P = Q.rows();
    if (P < 1) fail("q_matrix has no rows; expected one pose per row");
    if (Q.cols() != nq) fail("q_matrix has ", Q.cols(), " columns; the model has nq = ", nq);
    if (U.rows() != P || U.cols() != nu)
        fail("u_matrix has shape (", U.rows(), ", ", U.cols(), "); expected (", P, ", ", nu, ")");
    RowMat A = RowMat::Zero(P, nu);
    if (QDD) {
        if (QDD->rows() != P || QDD->cols() != nu)
            fail("qdd_matrix has shape (", QDD->rows(), ", ", QDD->cols(), "); expected (", P, ", ",
                 nu, ")");
        A = *QDD;
    }
    const int body = m.bodyIndex(stationBody);
    const Eigen::VectorXd zeroTau = Eigen::VectorXd::Zero(nu);
    const Eigen::Vector3d station = m.bodyMassCenter(body);

    // Poses as contiguous column vectors so the loop only calls the kernels.
    std::vector<Eigen::VectorXd> qs(P), us(P), as(P);
    for (long k = 0; k < P; ++k) {
        qs[k] = Q.row(k).transpose();
        us[k] = U.row(k).transpose();
        as[k] = A.row(k).transpose();
    }
    Eigen::MatrixXd J(3, nu), J6(6, nu);
    double sink = 0.0;  // results are read so that nothing is optimized away

    struct Kernel {
        const char* name;
        std::function<void(long)> call;
    };
    const std::vector<Kernel> kernels = {
        {"timer_overhead", [&](long) {}},
        {"set_position", [&](long k) { setPosition(m, d, qs[k]); }},
        {"set_state", [&](long k) { setState(m, d, qs[k], us[k]); }},
        {"mass_matrix",
         [&](long k) {
             setPosition(m, d, qs[k]);
             computeMassMatrix(m, d);
             sink += d.M(0, 0);
         }},
        {"marker_positions",
         [&](long k) {
             setPosition(m, d, qs[k]);
             computeMarkerPositions(m, d);
             sink += d.markers(0, 0);
         }},
        {"com_jacobian",
         [&](long k) {
             setPosition(m, d, qs[k]);
             computeCenterOfMass(m, d);
             sink += d.comJacobian(0, 0);
         }},
        {"station_jacobian",
         [&](long k) {
             setPosition(m, d, qs[k]);
             calcStationJacobian(m, d, body, station, J);
             sink += J(0, 0);
         }},
        {"inverse_dynamics",
         [&](long k) {
             setState(m, d, qs[k], us[k]);
             computeInverseDynamics(m, d, as[k]);
             sink += d.tau[0];
         }},
        {"forward_dynamics",
         [&](long k) {
             setState(m, d, qs[k], us[k]);
             computeForwardDynamics(m, d, zeroTau);
             sink += d.qdd[0];
         }},
        {"bias_and_gravity",
         [&](long k) {
             setState(m, d, qs[k], us[k]);
             computeBias(m, d);
             computeGravity(m, d);
             sink += d.bias[0] + d.gravity[0];
         }},
        {"frame_jacobian",
         [&](long k) {
             setPosition(m, d, qs[k]);
             calcFrameJacobian(m, d, body, J6);
             sink += J6(0, 0);
         }},
    };

    std::vector<std::vector<double>> ns(kernels.size());
    for (auto& v : ns) v.reserve(static_cast<size_t>(P) * repeats);
    {
        py::gil_scoped_release release;
        for (const Kernel& kn : kernels)  // warm-up sweep (caches, allocations), not recorded
            for (long k = 0; k < P; ++k) kn.call(k);
        // Kernels interleaved per sweep so that machine noise spreads evenly over them.
        for (int r = 0; r < repeats; ++r)
            for (size_t i = 0; i < kernels.size(); ++i)
                for (long k = 0; k < P; ++k) {
                    const auto t0 = Clock::now();
                    kernels[i].call(k);
                    const auto t1 = Clock::now();
                    ns[i].push_back(static_cast<double>(
                        std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
                }
    }

    py::dict out, ks;
    for (size_t i = 0; i < kernels.size(); ++i) ks[kernels[i].name] = summarize(ns[i], keepSamples);
    out["kernels"] = ks;
    out["poses"] = P;
    out["repeats"] = repeats;
    out["station_body"] = stationBody;
    out["checksum"] = sink;
    int major = 0, minor = 0, build = 0;
    SimTK_version_simbody(&major, &minor, &build);
    out["simbody_version"] = message(major, ".", minor, ".", build);
#ifdef __VERSION__
    out["compiler"] = std::string(__VERSION__);
#endif
#ifdef __OPTIMIZE__
    out["optimized"] = true;
#else
    out["optimized"] = false;
#endif
    out["clock"] = "std::chrono::steady_clock, one reading pair per call";
    return out;
}

}  // namespace

void bindBench(py::module_& m) {
    m.def("_bench_multibody", &benchMultibody, py::arg("model"), py::arg("q_matrix"),
          py::arg("u_matrix"), py::arg("repeats"), py::arg("qdd_matrix") = py::none(),
          py::arg("station_body") = "calcn_r", py::arg("keep_samples") = false,
          "Times the multibody kernels in C++ (for bench/bench_multibody.py). Each sample is one "
          "call at one pose: set q (or q, u) and realize, then compute. Poses are the rows of "
          "q_matrix [P x nq], u_matrix [P x nu] and qdd_matrix [P x nu] (zeros if None); every "
          "pose is visited `repeats` times after one warm-up sweep. Returns {'kernels': {name: "
          "{'median_ns', 'q25_ns', 'q75_ns', 'min_ns', 'count'}}, ...} for timer_overhead, "
          "set_position, set_state, mass_matrix, marker_positions, com_jacobian, "
          "station_jacobian (mass center of `station_body`), inverse_dynamics, "
          "forward_dynamics (tau = 0: gravity and velocity terms only), bias_and_gravity and "
          "frame_jacobian (of `station_body`).");
}
