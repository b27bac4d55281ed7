#include "neuromech/sim/integrator.hpp"

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

void checkIntegratorSettings(const IntegratorSettings& s, int n, const char* who) {
    if (n <= 0) fail(who, ": state size must be positive, got ", n);
    if (!(s.accuracy > 0)) fail(who, ": accuracy must be > 0, got ", s.accuracy);
    if (!(s.absoluteTolerance > 0))
        fail(who, ": absoluteTolerance must be > 0, got ", s.absoluteTolerance);
    if (!(s.minStep > 0) || !(s.maxStep >= s.minStep))
        fail(who, ": need 0 < minStep <= maxStep, got ", s.minStep, " and ", s.maxStep);
    if (!(s.initialStep > 0)) fail(who, ": initialStep must be > 0, got ", s.initialStep);
}

void checkIntegrationArguments(int n, const Eigen::VectorXd& y, double t0,
                               const std::vector<double>& reportTimes,
                               const std::vector<std::string>& names, const char* who) {
    checkSize("y", y.size(), n);
    if (!names.empty()) checkSize("names", static_cast<long>(names.size()), n);
    for (size_t i = 0; i < reportTimes.size(); ++i)
        if (!std::isfinite(reportTimes[i]) || reportTimes[i] < t0 ||
            (i > 0 && !(reportTimes[i] > reportTimes[i - 1])))
            fail(who, ": report times must be finite, >= t0 = ", t0,
                 " and strictly increasing; entry ", i, " is ", reportTimes[i]);
}

std::string stateComponentName(const std::vector<std::string>& names, int i) {
    return i >= 0 && i < static_cast<int>(names.size()) ? names[i] : message("y[", i, "]");
}

int firstBadComponent(const Eigen::VectorXd& v, double threshold) {
    for (int i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]) || std::abs(v[i]) > threshold) return i;
    return -1;
}

double calcErrorNorm(const Eigen::VectorXd& err, const Eigen::VectorXd& y,
                     const Eigen::VectorXd& ynew, const IntegratorSettings& s, int& worst) {
    double norm = 0.0, worstError = -1.0;
    worst = -1;
    for (int i = 0; i < err.size(); ++i) {
        const double sc =
            s.absoluteTolerance + s.accuracy * std::max(std::abs(y[i]), std::abs(ynew[i]));
        const double e = (err[i] / sc) * (err[i] / sc);
        norm += e;
        if (e > worstError) {
            worstError = e;
            worst = i;
        }
    }
    return std::sqrt(norm / static_cast<double>(err.size()));
}

double calcNextStep(const IntegratorSettings& s, const IntegratorStats& stats, double t, double h,
                    double target, bool& landing) {
    if (stats.accepted + stats.rejected >= s.maxSteps)
        throw SimulationError(
            message("simulation stopped at t = ", t, " s after ", s.maxSteps, " steps (maxSteps)"),
            t, -1, "");
    landing = false;
    double step = std::min(h, s.maxStep);
    if (t + step >= target - 1e-14 * std::max(1.0, std::abs(target))) {
        step = target - t;
        landing = true;
    }
    return step;
}

DormandPrince45::DormandPrince45(int n, IntegratorSettings s) : settings_(s) {
    checkIntegratorSettings(s, n, "integrator");
    for (auto* v : {&k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_, &ytmp_, &ynew_, &err_}) v->setZero(n);
}

void DormandPrince45::setInitialStep(double h) {
    if (!(h > 0)) fail("integrator: initialStep must be > 0, got ", h);
    settings_.initialStep = h;
}

void DormandPrince45::integrate(const OdeFunction& f, double t0, Eigen::VectorXd& y,
                                const std::vector<double>& reportTimes,
                                const ReportFunction& report,
                                const std::vector<std::string>& names) {
    const int n = static_cast<int>(k1_.size());
    checkIntegrationArguments(n, y, t0, reportTimes, names, "integrator");
    stats_ = {};
    const IntegratorSettings& s = settings_;
    // Dormand & Prince (1980) coefficients.
    constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
    constexpr double a21 = 1.0 / 5;
    constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
    constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
    constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                     a54 = -212.0 / 729;
    constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                     a65 = -5103.0 / 18656;
    constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784,
                     b6 = 11.0 / 84;
    constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
                     e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;

    // Evaluates f; returns the first component of k that is not finite, or -1.
    auto eval = [&](double t, const Eigen::VectorXd& yy, Eigen::VectorXd& k) {
        f(t, yy, k);
        ++stats_.evaluations;
        return firstBadComponent(k, std::numeric_limits<double>::infinity());
    };
    auto derivativeError = [&](double t, int bad, const Eigen::VectorXd& k, const char* why) {
        return SimulationError(message("simulation failed at t = ", t, " s: the derivative of '",
                                       stateComponentName(names, bad), "' is ", k[bad], why),
                               t, bad, stateComponentName(names, bad));
    };
    int bad = firstBadComponent(y, s.blowupThreshold);
    if (bad >= 0)
        throw SimulationError(message("simulation cannot start at t = ", t0, " s: '",
                                      stateComponentName(names, bad), "' is ", y[bad]),
                              t0, bad, stateComponentName(names, bad));
    double t = t0, h = std::min(s.initialStep, s.maxStep);
    size_t next = 0;
    while (next < reportTimes.size() && reportTimes[next] <= t0) report(reportTimes[next++], y);
    if (next >= reportTimes.size()) return;
    bad = eval(t, y, k1_);
    if (bad >= 0) throw derivativeError(t, bad, k1_, "");
    while (next < reportTimes.size()) {
        const double target = reportTimes[next];
        bool landing = false;
        const double step = calcNextStep(s, stats_, t, h, target, landing);
        // A stage whose derivative is not finite (e.g. a trial state outside a muscle model's
        // domain) rejects the step: retry with a quarter of it, down to minStep.
        int badStage = -1;
        double badTime = t;
        const Eigen::VectorXd* badK = nullptr;
        auto stage = [&](double ts, const Eigen::VectorXd& yy, Eigen::VectorXd& k) {
            if (badStage >= 0) return;
            const int b = eval(ts, yy, k);
            if (b >= 0) {
                badStage = b;
                badTime = ts;
                badK = &k;
            }
        };
        ytmp_ = y + step * a21 * k1_;
        stage(t + c2 * step, ytmp_, k2_);
        ytmp_ = y + step * (a31 * k1_ + a32 * k2_);
        stage(t + c3 * step, ytmp_, k3_);
        ytmp_ = y + step * (a41 * k1_ + a42 * k2_ + a43 * k3_);
        stage(t + c4 * step, ytmp_, k4_);
        ytmp_ = y + step * (a51 * k1_ + a52 * k2_ + a53 * k3_ + a54 * k4_);
        stage(t + c5 * step, ytmp_, k5_);
        ytmp_ = y + step * (a61 * k1_ + a62 * k2_ + a63 * k3_ + a64 * k4_ + a65 * k5_);
        stage(t + step, ytmp_, k6_);
        ynew_ = y + step * (b1 * k1_ + b3 * k3_ + b4 * k4_ + b5 * k5_ + b6 * k6_);
        stage(t + step, ynew_, k7_);
        if (badStage >= 0) {
            ++stats_.rejected;
            h = 0.25 * step;
            if (h < s.minStep)
                throw derivativeError(
                    badTime, badStage, *badK,
                    message(" (steps down to minStep = ", s.minStep, " s did not avoid it)")
                        .c_str());
            continue;
        }
        err_ = step * (e1 * k1_ + e3 * k3_ + e4 * k4_ + e5 * k5_ + e6 * k6_ + e7 * k7_);
        int worst = -1;  // the component with the largest scaled error
        const double norm = calcErrorNorm(err_, y, ynew_, s, worst);
        const double factor = norm == 0.0 ? 5.0 : std::clamp(0.9 * std::pow(norm, -0.2), 0.2, 5.0);
        if (norm <= 1.0) {
            ++stats_.accepted;
            stats_.lastStep = step;
            t = landing ? target : t + step;
            y = ynew_;
            k1_ = k7_;  // first same as last
            bad = firstBadComponent(y, s.blowupThreshold);
            if (bad >= 0)
                throw SimulationError(message("simulation blew up at t = ", t, " s: '",
                                              stateComponentName(names, bad), "' is ", y[bad],
                                              " (threshold ", s.blowupThreshold, ")"),
                                      t, bad, stateComponentName(names, bad));
            while (next < reportTimes.size() &&
                   reportTimes[next] <= t + 1e-14 * std::max(1.0, std::abs(t)))
                report(reportTimes[next++], y);
            // Keep the proposed size after a landing step that was cut short.
            h = landing ? std::max(h, step * factor) : step * factor;
        } else {
            ++stats_.rejected;
            h = step * std::max(0.2, factor);
            if (h < s.minStep)
                throw SimulationError(
                    message("simulation failed at t = ", t, " s: the step fell below minStep = ",
                            s.minStep, " s (error norm ", norm, ", largest in '",
                            stateComponentName(names, worst), "' = ", ynew_[worst], ")"),
                    t, worst, stateComponentName(names, worst));
        }
    }
}

}  // namespace neuromech
