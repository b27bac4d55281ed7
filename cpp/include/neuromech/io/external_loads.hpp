#pragma once
/// @file external_loads.hpp
/// OpenSim ExternalLoads .xml files: which columns of a data file are forces, points and torques,
/// which body they act on, and the frames they are expressed in.
#include <string>
#include <vector>

namespace neuromech {

/// One ExternalForce: columns `<forceIdentifier>x/y/z` [N], `<pointIdentifier>x/y/z` [m],
/// `<torqueIdentifier>x/y/z` [N m] of the data file, applied to `appliedToBody`.
struct ExternalForceSpec {
    std::string name;
    std::string appliedToBody;
    std::string forceExpressedIn = "ground";  ///< body whose frame the force/torque are in
    std::string pointExpressedIn = "ground";  ///< body whose frame the point is in
    std::string forceIdentifier, pointIdentifier, torqueIdentifier;  ///< column prefixes
    std::string dataSourceName;
    bool disabled = false;
    int line = 0;
};

/// The whole ExternalLoads file.
struct ExternalLoadsSpec {
    std::string name;
    std::string sourceFile;
    std::string dataFile;          ///< as written in the file (see resolvedDataFile)
    std::string resolvedDataFile;  ///< dataFile relative to the .xml's folder
    std::string kinematicsFile;    ///< external_loads_model_kinematics_file (may be empty)
    double lowpassCutoffForLoadKinematics = -1.0;  ///< [Hz], -1 = none
    std::vector<ExternalForceSpec> forces;
};

/// Reads an ExternalLoads .xml (any OpenSim format version). Errors name file, line and element.
ExternalLoadsSpec readExternalLoads(const std::string& path);
ExternalLoadsSpec readExternalLoadsString(const std::string& xml, const std::string& sourceName);

}  // namespace neuromech
