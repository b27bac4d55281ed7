#pragma once
/// @file integrator.hpp
/// Adaptive, error-controlled explicit Runge-Kutta integration (Dormand & Prince 1980, the
/// 5(4) pair of MATLAB's ode45) of y' = f(t, y), with steps landing exactly on report times and a
/// SimulationError that says when, where and what went wrong.
#include <Eigen/Core>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace neuromech {

/// Accuracy and limits of an integration.
struct IntegratorSettings {
    double accuracy = 1e-6;  ///< relative tolerance per component
    double absoluteTolerance = 1e-8;
    double initialStep = 1e-4;      ///< [s]
    double minStep = 1e-12;         ///< [s]; a step this small that still fails is an error
    double maxStep = 0.01;          ///< [s]
    long maxSteps = 50'000'000;     ///< accepted + rejected steps
    double blowupThreshold = 1e10;  ///< |y_i| above this is a blow-up
};

/// Raised when the integration cannot go on: a non-finite derivative or state, a blow-up, a
/// step below the minimum. Carries the time, the state component and its name.
class SimulationError : public std::runtime_error {
  public:
    SimulationError(const std::string& what, double time, int index, std::string quantity)
        : std::runtime_error(what), time_(time), index_(index), quantity_(std::move(quantity)) {}
    double time() const { return time_; }                      ///< [s]
    int index() const { return index_; }                       ///< state component, or -1
    const std::string& quantity() const { return quantity_; }  ///< its name ("" if unnamed)

  private:
    double time_;
    int index_;
    std::string quantity_;
};

/// y' = f(t, y): writes ydot (already sized like y).
using OdeFunction = std::function<void(double t, const Eigen::VectorXd& y, Eigen::VectorXd& ydot)>;
/// Called at each report time with the state there.
using ReportFunction = std::function<void(double t, const Eigen::VectorXd& y)>;

/// Throws std::invalid_argument (messages prefixed by `who`) unless n > 0 and the settings are
/// usable (tolerances > 0, 0 < minStep <= maxStep, initialStep > 0).
void checkIntegratorSettings(const IntegratorSettings& s, int n, const char* who);
/// Throws std::invalid_argument unless y has n entries, `names` n or none, and the report times
/// are finite, >= t0 and strictly increasing.
void checkIntegrationArguments(int n, const Eigen::VectorXd& y, double t0,
                               const std::vector<double>& reportTimes,
                               const std::vector<std::string>& names, const char* who);
/// names[i] when there is one, else "y[i]".
std::string stateComponentName(const std::vector<std::string>& names, int i);
/// The first component of v that is not finite or exceeds `threshold` in magnitude, or -1.
int firstBadComponent(const Eigen::VectorXd& v, double threshold);

/// Counters of one integration.
struct IntegratorStats {
    long accepted = 0, rejected = 0, evaluations = 0;
    double lastStep = 0.0;
};

/// Hairer's RMS norm of the error estimate `err` against the mixed tolerance of `s` at the
/// states y and ynew (scale absoluteTolerance + accuracy max(|y_i|, |ynew_i|)); `worst`
/// receives the component with the largest scaled error.
double calcErrorNorm(const Eigen::VectorXd& err, const Eigen::VectorXd& y,
                     const Eigen::VectorXd& ynew, const IntegratorSettings& s, int& worst);
/// The next step [s] from t toward `target`: min(h, maxStep), cut to land exactly on the
/// target (then `landing` is true). Throws SimulationError once `stats` counts maxSteps.
double calcNextStep(const IntegratorSettings& s, const IntegratorStats& stats, double t, double h,
                    double target, bool& landing);

/// Dormand-Prince 5(4) with FSAL and Hairer's error norm; workspace sized once for n states.
class DormandPrince45 {
  public:
    explicit DormandPrince45(int n, IntegratorSettings settings = {});
    /// Integrates from (t0, y) through `reportTimes` (strictly increasing, >= t0), calling
    /// `report` at each; y holds the final state. `names` (size n or empty) names components in
    /// errors. A step whose stage derivatives are not finite (a trial state outside the model's
    /// domain) is rejected and retried with a quarter of its size; below minStep, or at t0, it is
    /// a SimulationError naming the component. Throws SimulationError; the states reported so
    /// far stay with the caller.
    void integrate(const OdeFunction& f, double t0, Eigen::VectorXd& y,
                   const std::vector<double>& reportTimes, const ReportFunction& report,
                   const std::vector<std::string>& names = {});
    const IntegratorStats& stats() const { return stats_; }
    const IntegratorSettings& settings() const { return settings_; }
    /// Step size [s] tried first by the next integrate() (e.g. the last step of the previous
    /// call, when integration resumes after a control update); must be > 0.
    void setInitialStep(double h);

  private:
    IntegratorSettings settings_;
    IntegratorStats stats_;
    Eigen::VectorXd k1_, k2_, k3_, k4_, k5_, k6_, k7_, ytmp_, ynew_, err_;
};

}  // namespace neuromech
