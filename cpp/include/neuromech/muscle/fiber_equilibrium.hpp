#pragma once
/// @file fiber_equilibrium.hpp
/// The fiber-tendon equilibrium iteration shared by Thelen2003Muscle and
/// Millard2012EquilibriumMuscle: OpenSim 4.6's estimateMuscleFiberState Newton iteration on the
/// fiber length l_M with its step-halving line search, and the classification of its outcome
/// (Millard et al. 2013, J Biomech Eng 135:021005, appendix; Thelen 2003). The model supplies the
/// force error F_M cos(alpha) - F_T and its slope; this function owns the iteration.
#include <string_view>
#include <type_traits>
#include <utility>

#include "neuromech/muscle/muscle_equilibrium.hpp"

namespace neuromech {

template <class Signature>
class FunctionRef;

/// Non-owning reference to a callable (type-erased, never allocates); the callable must outlive
/// the reference.
template <class R, class... Args>
class FunctionRef<R(Args...)> {
  public:
    template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, FunctionRef>>>
    FunctionRef(F& f)  // NOLINT(google-explicit-constructor): wraps lambdas at the call site
        : obj_(static_cast<void*>(&f)), call_([](void* o, Args... a) -> R {
              return (*static_cast<F*>(o))(std::forward<Args>(a)...);
          }) {}
    R operator()(Args... a) const { return call_(obj_, std::forward<Args>(a)...); }

  private:
    void* obj_;
    R (*call_)(void*, Args...);
};

/// The model's steps of the iteration (OpenSim's lambdas of estimateMuscleFiberState), each
/// acting on the model's own working variables.
struct FiberEquilibriumSteps {
    FunctionRef<void()> position;     ///< from l_M: pennation, tendon length, normalized lengths
    FunctionRef<void()> multipliers;  ///< curve multipliers at the current lengths
    FunctionRef<void()> initialVelocity;  ///< the velocity state of the initial guess (f_V = 1)
    FunctionRef<void()>
        forceError;                ///< fiber force, its part along the tendon, tendon force, error
    FunctionRef<void()> partials;  ///< derivatives of those forces with respect to l_M
    FunctionRef<void()> velocity;  ///< fiber velocity (MTU speed shared by stiffness) and f_V
};

/// The model's working variables that the iteration reads and writes.
struct FiberEquilibriumVariables {
    double& fiberLength;                   ///< l_M [m]: the initial guess in, the final value out
    const double& forceError;              ///< F_M cos(alpha) - F_T [N] (set by steps.forceError)
    const double& dFiberForceAlongTendon;  ///< d(F_M cos alpha) / d l_M [N/m] (steps.partials)
    const double& dTendonForce;            ///< d F_T / d l_M [N/m] (steps.partials)
};

/// Settings of the iteration.
struct FiberEquilibriumSettings {
    const char* muscleClass = "";  ///< OpenSim class name, for messages
    std::string_view name;         ///< the muscle's name, for messages
    double tolerance = 0;          ///< on |force error| [N]
    int maxIterations = 0;         ///< Newton iterations
    double minFiberLength = 0;     ///< [m]: steps are clamped to it
    double activation = 0;         ///< the (clamped) activation used, for messages
};

/// Runs the iteration from the fiber length v.fiberLength [m] (updated in place: the final l_M,
/// the minimum at the lower bound). Returns status (Converged, FiberAtLowerBound or Failed),
/// iterations, residual [N] and, when Failed, message and a NaN state; the caller fills
/// fiberStateValue and state otherwise. Exceptions thrown by the steps become Failed.
EquilibriumResult solveFiberEquilibrium(const FiberEquilibriumVariables& v,
                                        const FiberEquilibriumSteps& steps,
                                        const FiberEquilibriumSettings& settings);

}  // namespace neuromech
