#pragma once
/// @file rosenbrock2.hpp
/// Linearly implicit, error-controlled integration of y' = f(t, y) by the two-stage Rosenbrock
/// W-method ROS2 (Verwer, Spee, Blom & Hundsdorfer 1999, SIAM J. Sci. Comput. 20:1456), which
/// is second order for any approximation W of the Jacobian df/dy and L-stable when W is exact.
/// The caller supplies W through a LinearlyImplicitSystem that forms and solves
/// (I - gamma h W) k = r, so a structured system (e.g. only the stiff contact forces' Jacobian,
/// closed_loop_simulation.hpp) costs far less than a dense Jacobian.
#include <Eigen/Core>
#include <functional>

#include "neuromech/sim/integrator.hpp"

namespace neuromech {

/// The linear systems of a linearly implicit method: `prepare(t, y, gh, ft)` forms and factors
/// (I - gh W(t, y)) at a step's start state (gh = gamma h [s]) and fills ft [n] with (an
/// approximation of) df/dt there, or zeros (needed for accuracy when a stiff term is forced
/// in time, e.g. friction against a moving platform); `solve(r)` then overwrites r [n] with
/// (I - gh W)^-1 r, for both stages of that step.
struct LinearlyImplicitSystem {
    std::function<void(double t, const Eigen::VectorXd& y, double gammaH, Eigen::VectorXd& ft)>
        prepare;
    std::function<void(Eigen::VectorXd& r)> solve;
};

/// ROS2 (non-autonomous form: (I - gh W) k1 = f(t, y) + gh ft, (I - gh W) k2 = f(t + h, y +
/// h k1) - 2 k1 - gh ft, y+ = y + 3/2 h k1 + 1/2 h k2) with an embedded first-order solution for
/// step-size control (error = y_ros2 - (y + h k1) = h (k1 + k2) / 2), Hairer's RMS error norm with
/// the mixed tolerance of IntegratorSettings, steps landing exactly on report times; workspace
/// sized once for n states.
class Rosenbrock2 {
  public:
    /// gamma = 1 + 1/sqrt(2), the L-stable choice of Verwer et al.
    static constexpr double gamma = 1.7071067811865475244;

    explicit Rosenbrock2(int n, IntegratorSettings settings = {});
    /// Integrates from (t0, y) through `reportTimes` (strictly increasing, >= t0), calling
    /// `report` at each; y holds the final state. Same contract as DormandPrince45::integrate:
    /// a second stage whose derivative is not finite rejects the step (retried with a quarter of
    /// it), a non-finite derivative at an accepted state is an error;
    /// below minStep, a blow-up or too many steps throw SimulationError naming the component
    /// (from `names`, size n or empty); the states reported so far stay with the caller.
    void integrate(const OdeFunction& f, const LinearlyImplicitSystem& system, double t0,
                   Eigen::VectorXd& y, const std::vector<double>& reportTimes,
                   const ReportFunction& report, const std::vector<std::string>& names = {});
    const IntegratorStats& stats() const { return stats_; }
    const IntegratorSettings& settings() const { return settings_; }
    /// Step size [s] tried first by the next integrate(); must be > 0.
    void setInitialStep(double h);

  private:
    IntegratorSettings settings_;
    IntegratorStats stats_;
    Eigen::VectorXd f0_, ft_, k1_, k2_, ytmp_, ynew_, err_;
};

}  // namespace neuromech
