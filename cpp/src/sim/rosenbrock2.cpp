#include "neuromech/sim/rosenbrock2.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "neuromech/core/error.hpp"

namespace neuromech {

Rosenbrock2::Rosenbrock2(int n, IntegratorSettings s) : settings_(s) {
    checkIntegratorSettings(s, n, "Rosenbrock2");
    for (auto* v : {&f0_, &ft_, &k1_, &k2_, &ytmp_, &ynew_, &err_}) v->setZero(n);
}

void Rosenbrock2::setInitialStep(double h) {
    if (!(h > 0)) fail("Rosenbrock2: initialStep must be > 0, got ", h);
    settings_.initialStep = h;
}

void Rosenbrock2::integrate(const OdeFunction& f, const LinearlyImplicitSystem& system, double t0,
                            Eigen::VectorXd& y, const std::vector<double>& reportTimes,
                            const ReportFunction& report, const std::vector<std::string>& names) {
    const int n = static_cast<int>(k1_.size());
    checkIntegrationArguments(n, y, t0, reportTimes, names, "Rosenbrock2");
    if (!system.prepare || !system.solve)
        fail("Rosenbrock2: the linearly implicit system needs both prepare and solve");
    stats_ = {};
    const IntegratorSettings& s = settings_;
    const double inf = std::numeric_limits<double>::infinity();
    int bad = firstBadComponent(y, s.blowupThreshold);
    if (bad >= 0)
        throw SimulationError(message("simulation cannot start at t = ", t0, " s: '",
                                      stateComponentName(names, bad), "' is ", y[bad]),
                              t0, bad, stateComponentName(names, bad));
    double t = t0, h = std::min(s.initialStep, s.maxStep);
    bool f0Valid = false;  // f0_ = f(t, y)
    size_t next = 0;
    while (next < reportTimes.size() && reportTimes[next] <= t0) report(reportTimes[next++], y);
    while (next < reportTimes.size()) {
        const double target = reportTimes[next];
        bool landing = false;
        const double step = calcNextStep(s, stats_, t, h, target, landing);
        // Stage 1: (I - gamma h W) k1 = f(t, y); f(t, y) is evaluated once per accepted state.
        if (!f0Valid) {
            f(t, y, f0_);
            ++stats_.evaluations;
            bad = firstBadComponent(f0_, inf);
            if (bad >= 0)
                throw SimulationError(
                    message("simulation failed at t = ", t, " s: the derivative of '",
                            stateComponentName(names, bad), "' is ", f0_[bad]),
                    t, bad, stateComponentName(names, bad));
            f0Valid = true;
        }
        ft_.setZero();
        system.prepare(t, y, gamma * step, ft_);
        const double gh = gamma * step;
        k1_ = f0_ + gh * ft_;
        system.solve(k1_);
        // Stage 2: (I - gamma h W) k2 = f(t + h, y + h k1) - 2 k1.
        ytmp_ = y + step * k1_;
        f(t + step, ytmp_, k2_);
        ++stats_.evaluations;
        const int badStage = firstBadComponent(k2_, inf);
        if (badStage >= 0) {
            // A trial state outside the model's domain: retry with a quarter of the step.
            ++stats_.rejected;
            h = 0.25 * step;
            if (h < s.minStep)
                throw SimulationError(
                    message("simulation failed at t = ", t + step, " s: the derivative of '",
                            stateComponentName(names, badStage), "' is ", k2_[badStage],
                            " (steps down to minStep = ", s.minStep, " s did not avoid it)"),
                    t + step, badStage, stateComponentName(names, badStage));
            continue;
        }
        k2_ -= 2.0 * k1_ + gh * ft_;
        system.solve(k2_);
        ynew_ = y + (1.5 * step) * k1_ + (0.5 * step) * k2_;
        // Error against the embedded first-order solution y + h k1: h (k1 + k2) / 2.
        err_ = (0.5 * step) * (k1_ + k2_);
        int worst = -1;
        double norm = calcErrorNorm(err_, y, ynew_, s, worst);
        if (!std::isfinite(norm)) norm = inf;
        // The error estimate is O(h^2): exponent 1/2.
        const double factor =
            norm == 0.0 ? 5.0 : std::clamp(0.9 / std::sqrt(std::max(norm, 1e-300)), 0.2, 5.0);
        if (norm <= 1.0) {
            ++stats_.accepted;
            stats_.lastStep = step;
            t = landing ? target : t + step;
            y = ynew_;
            f0Valid = false;
            bad = firstBadComponent(y, s.blowupThreshold);
            if (bad >= 0)
                throw SimulationError(message("simulation blew up at t = ", t, " s: '",
                                              stateComponentName(names, bad), "' is ", y[bad],
                                              " (threshold ", s.blowupThreshold, ")"),
                                      t, bad, stateComponentName(names, bad));
            while (next < reportTimes.size() &&
                   reportTimes[next] <= t + 1e-14 * std::max(1.0, std::abs(t)))
                report(reportTimes[next++], y);
            h = landing ? std::max(h, step * factor) : step * factor;
        } else {
            ++stats_.rejected;
            h = step * factor;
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
