#pragma once
/// @file osim_reader.hpp
/// Reads OpenSim .osim files (formats 30000 and 40000-40600) into a ModelSpec. The 3.x layout
/// (joints inside bodies, location_in_parent / orientation_in_parent) is upgraded on read.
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
