#include "neuromech/muscle/fiber_equilibrium.hpp"

#include <cmath>
#include <exception>

#include "muscle_numerics.hpp"
#include "neuromech/core/error.hpp"

namespace neuromech {

// OpenSim 4.6 Thelen2003Muscle / Millard2012EquilibriumMuscle::estimateMuscleFiberState, step for
// step (the two share this loop; Millard et al. 2013).
EquilibriumResult solveFiberEquilibrium(const FiberEquilibriumVariables& v,
                                        const FiberEquilibriumSteps& steps,
                                        const FiberEquilibriumSettings& set) {
    EquilibriumResult r;
    double& lce = v.fiberLength;
    const double tol = set.tolerance, minFL = set.minFiberLength;
    double ferr = 0;
    int iter = 0;
    try {
        steps.position();
        steps.multipliers();
        steps.initialVelocity();
        steps.partials();
        steps.velocity();
        steps.forceError();
        steps.partials();
        ferr = v.forceError;
        double ferrPrev = ferr, lcePrev = lce;
        while (std::abs(ferr) > tol && iter < set.maxIterations) {
            const double dferr_d_lce = v.dFiberForceAlongTendon - v.dTendonForce;
            double h = 1.0;
            while (std::abs(ferr) >= std::abs(ferrPrev)) {
                const double delta = -h * ferrPrev / dferr_d_lce;
                if (std::abs(delta) > numerics::kSignificantReal) {
                    lce = lcePrev + delta;
                } else {
                    lce = lcePrev - numerics::sign(delta) * numerics::kSqrtEps;
                    h = 0;
                }
                if (lce < minFL) lce = minFL;
                steps.position();
                steps.multipliers();
                steps.forceError();
                ferr = v.forceError;
                if (h <= numerics::kSqrtEps) break;
                h = 0.5 * h;
            }
            ferrPrev = ferr;
            lcePrev = lce;
            steps.partials();
            steps.velocity();
            ++iter;
        }
    } catch (const std::exception& e) {
        r.status = EquilibriumStatus::Failed;
        r.iterations = iter;
        r.message = message(set.muscleClass, " '", set.name, "': equilibrium failed: ", e.what());
        r.state = numerics::nanState();
        return r;
    }
    r.iterations = iter;
    r.residual = ferr;
    if (std::abs(ferr) < tol) {
        r.status = EquilibriumStatus::Converged;
    } else if (lce <= minFL) {
        r.status = EquilibriumStatus::FiberAtLowerBound;
        lce = minFL;
    } else {
        r.status = EquilibriumStatus::Failed;
        r.message =
            message(set.muscleClass, " '", set.name, "': equilibrium error ", std::abs(ferr),
                    " N exceeds the tolerance ", tol, " N after ", set.maxIterations,
                    " Newton iterations (activation ", set.activation, ", fiber length ", lce, ")");
        r.state = numerics::nanState();
    }
    return r;
}

}  // namespace neuromech
