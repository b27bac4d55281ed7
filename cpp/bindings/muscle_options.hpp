#pragma once
// The model's muscles as the Python constructors of MuscleDrivenModel and MuscleDrivenClosedLoop
// take them: the file's muscles, optionally all with rigid tendons and/or without activation
// dynamics.
#include <vector>

#include "neuromech/multibody/model.hpp"
#include "neuromech/muscle/muscle_reader.hpp"

namespace neuromech::py_bindings {

/// readMuscles(model.spec()) with ignoreTendonCompliance = true for every muscle when
/// `rigidTendon` (OpenSim's ignore_tendon_compliance) and ignoreActivationDynamics = true when
/// not `activationDynamics` (the muscle models that do not support it reject it later).
inline std::vector<MuscleSpec> musclesWithOptions(const Model& model, bool rigidTendon,
                                                  bool activationDynamics) {
    std::vector<MuscleSpec> specs = readMuscles(model.spec());
    for (MuscleSpec& s : specs) {
        if (rigidTendon) s.ignoreTendonCompliance = true;
        if (!activationDynamics) s.ignoreActivationDynamics = true;
    }
    return specs;
}

}  // namespace neuromech::py_bindings
