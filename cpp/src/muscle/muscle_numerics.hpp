#pragma once
// Private helpers of the muscle models: Simbody's numerical constants (so that the algorithms
// take the same branches as OpenSim's) and a NaN-filled state for failures.
#include <cmath>
#include <limits>

#include "neuromech/muscle/muscle_equilibrium.hpp"

namespace neuromech::numerics {

constexpr double kEps = std::numeric_limits<double>::epsilon();
/// SimTK::SignificantReal = eps^(7/8).
inline const double kSignificantReal = std::pow(kEps, 0.875);
/// SimTK::SqrtEps.
inline const double kSqrtEps = std::sqrt(kEps);
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// SimTK::sign: -1, 0 or 1.
inline double sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

/// A state whose every number is NaN (the result of a failed equilibrium).
inline MuscleState nanState() {
    MuscleState m;
    double* fields[] = {&m.activation,
                        &m.fiberLength,
                        &m.normFiberLength,
                        &m.pennationAngle,
                        &m.fiberLengthAlongTendon,
                        &m.tendonLength,
                        &m.normTendonLength,
                        &m.fiberVelocity,
                        &m.normFiberVelocity,
                        &m.fiberVelocityAlongTendon,
                        &m.pennationAngularVelocity,
                        &m.tendonVelocity,
                        &m.activeForceLengthMultiplier,
                        &m.passiveForceMultiplier,
                        &m.forceVelocityMultiplier,
                        &m.normTendonForce,
                        &m.activeFiberForce,
                        &m.passiveFiberForce,
                        &m.fiberDampingForce,
                        &m.fiberForce,
                        &m.fiberForceAlongTendon,
                        &m.tendonForce};
    for (double* f : fields) *f = kNaN;
    return m;
}

}  // namespace neuromech::numerics
