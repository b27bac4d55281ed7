#include "neuromech/sim/forward_simulation.hpp"

#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

ControlSetExcitations::ControlSetExcitations(const MuscleDrivenModel& model,
                                             const ControlSetSpec& set) {
    const MuscleSet& muscles = model.muscles();
    controls_.resize(muscles.size());
    const std::string ext = ".excitation";
    for (const ControlLinearSpec& c : set.controls) {
        std::string actuator = c.name;
        if (actuator.size() > ext.size() &&
            actuator.compare(actuator.size() - ext.size(), ext.size(), ext) == 0)
            actuator.erase(actuator.size() - ext.size());
        int i = -1;
        for (int k = 0; k < muscles.size(); ++k)
            if (muscles.names()[k] == actuator || muscles.names()[k] == c.name) i = k;
        if (i < 0) {
            for (const RawElementSpec& f : model.model().spec().forces)
                if (f.name == actuator)
                    fail(set.sourceFile, ":", c.line, ": control '", c.name, "' drives <", f.type,
                         "> '", actuator, "', which is not a muscle; only muscles are simulated");
            std::string names;
            for (int k = 0; k < muscles.size() && k < 12; ++k)
                names += (k ? ", " : "") + muscles.names()[k];
            if (muscles.size() > 12) names += ", ...";
            fail(set.sourceFile, ":", c.line, ": control '", c.name, "': model '",
                 model.model().name(), "' has no actuator named '", actuator, "' (muscles: ", names,
                 ")");
        }
        if (!controls_[i].times.empty())
            fail(set.sourceFile, ":", c.line, ": control '", c.name, "' drives muscle '",
                 muscles.names()[i], "', which the control of line ", controls_[i].line,
                 " already drives");
        controls_[i] = c;
    }
    for (int i = 0; i < muscles.size(); ++i)
        if (controls_[i].times.empty()) uncontrolled_.push_back(muscles.names()[i]);
}

void ControlSetExcitations::evaluate(double t, Eigen::Ref<Eigen::VectorXd> e) const {
    checkSize("excitations", e.size(), static_cast<long>(controls_.size()));
    for (size_t i = 0; i < controls_.size(); ++i)
        e[i] = controls_[i].times.empty() ? 0.0 : calcControlValue(controls_[i], t);
}

ExcitationFunction ControlSetExcitations::function() const {
    return [self = *this](double t, Eigen::Ref<Eigen::VectorXd> e) { self.evaluate(t, e); };
}

Eigen::VectorXd initialStateFromTable(const MuscleDrivenModel& model, const TimeSeriesTable& table,
                                      double t0, bool allowMissing,
                                      std::vector<std::string>* defaulted) {
    const std::string src =
        table.sourceFile.empty() ? std::string("states table") : table.sourceFile;
    if (table.numRows() == 0) fail(src, ": no rows of states");
    if (!std::isfinite(t0)) fail("initial time must be finite, got ", t0);
    int row = -1;
    for (int r = 0; r < table.numRows(); ++r)
        if (table.time[r] <= t0 + 1e-12 * std::max(1.0, std::abs(t0))) row = r;
    if (row < 0)
        fail(src, ": no row at or before the initial time ", t0, " s (first row at ", table.time[0],
             " s)");
    Eigen::VectorXd x = model.defaultState();
    const auto& names = model.stateNames();
    const auto& legacy = model.legacyStateNames();
    const int nq = model.nq(), nu = model.nu();
    // Only a header that says inDegrees=yes: states files are in radians (readStorage assumes
    // degrees for headers without version and inDegrees, as old SIMM motions; ForwardTool does
    // not).
    const auto deg = table.metadata.find("inDegrees");
    const bool inDegrees = table.inDegrees == 1 && deg != table.metadata.end() &&
                           (deg->second == "yes" || deg->second == "Yes" || deg->second == "true");
    std::vector<std::string> missing;
    for (int k = 0; k < model.numStates(); ++k) {
        // Tail of the 4.x name: "/C/value" or "/M/activation".
        const std::string& n = names[k];
        const size_t cut = n.rfind('/', n.rfind('/') - 1);
        const std::string tail = n.substr(cut);
        int col = -1;
        for (int c = 0; c < table.numColumns() && col < 0; ++c)
            if (table.labels[c] == n) col = c;
        for (int c = 0; c < table.numColumns() && col < 0; ++c)
            if (table.labels[c] == legacy[k]) col = c;
        for (int c = 0; c < table.numColumns() && col < 0; ++c) {
            const std::string& l = table.labels[c];
            if (l.size() >= tail.size() &&
                l.compare(l.size() - tail.size(), tail.size(), tail) == 0)
                col = c;
        }
        if (col < 0) {
            missing.push_back(n);
            continue;
        }
        double v = table.data(row, col);
        if (inDegrees && k < nq + nu && model.model().coordinateIsRotational()[k < nq ? k : k - nq])
            v *= M_PI / 180.0;
        if (!std::isfinite(v))
            fail(src, ": column '", table.labels[col], "' is not finite at t = ", table.time[row]);
        x[k] = v;
    }
    if (!missing.empty() && !allowMissing) {
        std::string list;
        for (size_t i = 0; i < missing.size() && i < 8; ++i) list += (i ? ", " : "") + missing[i];
        if (missing.size() > 8) list += message(", ... (", missing.size(), " in all)");
        fail(src, ": no column for state(s) ", list, " of model '", model.model().name(),
             "' (expected the 4.x name, its tail, or the 3.x name such as '", legacy[0], "')");
    }
    if (defaulted) *defaulted = missing;
    return x;
}

ForwardResult simulateForward(const MuscleDrivenModel& model, const ExcitationFunction& excitations,
                              double t0, const Eigen::VectorXd& x0,
                              const std::vector<double>& reportTimes,
                              const IntegratorSettings& settings,
                              const AppliedForceFunction* applied) {
    checkSize("x0", x0.size(), model.numStates());
    if (!excitations) fail("simulateForward: no excitation function");
    if (reportTimes.empty()) fail("simulateForward: no report times");
    ForwardResult out;
    out.states.name = "states";
    out.states.labels = model.stateNames();
    out.states.inDegrees = 0;
    out.states.time.resize(static_cast<long>(reportTimes.size()));
    out.states.data.resize(static_cast<long>(reportTimes.size()), model.numStates());
    MuscleDrivenData ws(model);
    Eigen::VectorXd e(model.numMuscles());
    Eigen::VectorXd x = x0;
    long row = 0;
    DormandPrince45 integrator(model.numStates(), settings);
    const OdeFunction f = [&](double t, const Eigen::VectorXd& y, Eigen::VectorXd& ydot) {
        excitations(t, e);
        computeMuscleDrivenDerivative(model, ws, t, y, e, ydot, applied);
    };
    const ReportFunction report = [&](double t, const Eigen::VectorXd& y) {
        out.states.time[row] = t;
        out.states.data.row(row++) = y.transpose();
    };
    integrator.integrate(f, t0, x, reportTimes, report, model.stateNames());
    out.stats = integrator.stats();
    return out;
}

std::vector<double> uniformReportTimes(double t0, double tFinal, double dt) {
    if (!std::isfinite(t0) || !std::isfinite(tFinal) || !(tFinal > t0))
        fail("final time must be after the initial time ", t0, " s, got ", tFinal, " s");
    if (!(dt > 0) || !std::isfinite(dt)) fail("report interval must be > 0, got ", dt);
    std::vector<double> t;
    const long n = static_cast<long>(std::floor((tFinal - t0) / dt + 1e-9));
    for (long k = 0; k <= n; ++k) t.push_back(t0 + k * dt);
    if (tFinal - t.back() > 1e-9 * dt || t.size() == 1)
        t.push_back(tFinal);
    else
        t.back() = tFinal;
    return t;
}

}  // namespace neuromech
