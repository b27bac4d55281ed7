#pragma once
/// @file scaling.hpp
/// Scaling of a ModelSpec's lengths and masses, uniformly or per segment (subject scaling and
/// robustness sweeps). Lengths scale frame offsets, mass centers, markers and translational
/// transform functions (except an identity LinearFunction, which is a translational degree of
/// freedom in meters, as in OpenSim); inertias scale as m * L^2.
#include <map>
#include <string>

#include "neuromech/multibody/model_spec.hpp"

namespace neuromech {

/// Per-body factors. A body missing from the maps keeps factor 1.
struct ScaleFactors {
    double length = 1.0;  ///< uniform length factor, multiplied with per-body factors
    double mass = 1.0;    ///< uniform mass factor
    std::map<std::string, double> bodyLength;  ///< per-body length factor
    std::map<std::string, double> bodyMass;    ///< per-body mass factor
};

/// Returns a scaled copy. Joint offsets in a body frame scale with that body's length factor;
/// inertia scales with mass factor times length factor squared. Throws on non-positive factors
/// or unknown body names.
ModelSpec scaleModel(const ModelSpec& spec, const ScaleFactors& factors);

}  // namespace neuromech
