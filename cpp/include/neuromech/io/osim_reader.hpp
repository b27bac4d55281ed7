#pragma once
/// @file osim_reader.hpp
/// Reads OpenSim .osim files (formats 30000 and 40000-40600) into a ModelSpec. The 3.x layout
/// (joints inside bodies, location_in_parent / orientation_in_parent) is upgraded on read the way
/// OpenSim 4.x upgrades it, including its rounding of those joint offsets and of the body inertias
/// (inertia_xx ... inertia_yz) to 6 significant digits, so that both give the same numbers on the
/// same file.
#include <string>

#include "neuromech/multibody/model_spec.hpp"

namespace neuromech {

/// Options for readOsim.
struct OsimReadOptions {
    /// Unknown elements are errors when true, warnings (in ModelSpec::warnings) when false.
    bool strict = true;
};

/// Reads a model file. Errors (std::invalid_argument) name the file, line and element.
ModelSpec readOsim(const std::string& path, const OsimReadOptions& options = {});
/// Reads a model from XML text; `sourceName` is used in messages.
ModelSpec readOsimString(const std::string& xml, const std::string& sourceName = "<string>",
                         const OsimReadOptions& options = {});

}  // namespace neuromech
