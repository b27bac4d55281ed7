#include "neuromech/muscle/activation.hpp"

#include <cmath>

namespace neuromech {

// Thelen (2003) eqs. 1-2, as OpenSim's MuscleFirstOrderActivationDynamicModel::calcDerivative.
double firstOrderActivationDerivative(double u, double a, double tauAct, double tauDeact,
                                      double aMin) {
    const double ac = clampActivation(a, aMin);
    const double tau = (u > ac) ? tauAct * (0.5 + 1.5 * ac) : tauDeact / (0.5 + 1.5 * ac);
    return (u - ac) / tau;
}

// De Groote et al. (2016) eq. 2 (tanh-smoothed switch), as OpenSim's DeGrooteFregly2016Muscle.
double deGrooteActivationDerivative(double u, double a, double tauAct, double tauDeact, double b) {
    const double factor = 0.5 + 1.5 * a;
    const double rateAct = 1.0 / (tauAct * factor);
    const double rateDeact = factor / tauDeact;
    const double f = 0.5 * std::tanh(b * (u - a));
    return (rateAct * (f + 0.5) + rateDeact * (-f + 0.5)) * (u - a);
}

}  // namespace neuromech
