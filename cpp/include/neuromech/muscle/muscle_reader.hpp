#pragma once
/// @file muscle_reader.hpp
/// Reads the Hill-type muscles of a model from the force elements an .osim file holds
/// (ModelSpec::forces: the ForceSet and the model's <components>): Thelen2003Muscle,
/// Millard2012EquilibriumMuscle (with its four curve objects) and DeGrooteFregly2016Muscle,
/// their paths (readPathXml) and every parameter, with OpenSim 4.6's defaults for those the
/// file leaves out.
#include <string>
#include <vector>

#include "neuromech/multibody/model_spec.hpp"
#include "neuromech/muscle/muscle_spec.hpp"

namespace neuromech {

/// A number property of an OpenSim muscle class (or of one of its curve objects) and the
/// MuscleSpec field it fills (same units as the property).
struct MuscleNumberProperty {
    const char* name;           ///< OpenSim property name
    double MuscleSpec::*field;  ///< the field it fills
};

/// The model-specific number properties that map one to one onto MuscleSpec fields, in the order
/// readMuscleXml reads them: `object` "" for the muscle element's own properties, or one of
/// Millard's curve objects ("ActiveForceLengthCurve", "ForceVelocityCurve"); empty for others.
/// Shared by readMuscleXml and MuscleSet.parameters (Python), so the two name them alike.
const std::vector<MuscleNumberProperty>& muscleNumberProperties(MuscleModel model,
                                                                const std::string& object = "");

/// Whether an element type is one of the muscle classes readMuscles understands.
bool isSupportedMuscleType(const std::string& type);

/// Parses one muscle element (`elementXml`: the whole <Thelen2003Muscle ...> etc.).
/// `where` prefixes messages ("file.osim:123: Thelen2003Muscle 'glmax1_r'"); `formatVersion` is
/// the file's (3.x renames are accepted). Throws std::invalid_argument on a missing or unusable
/// value (negative optimal fiber length, a curve parameter outside its range, ...).
MuscleSpec readMuscleXml(const std::string& elementXml, const std::string& where,
                         int formatVersion = 40000);

/// Parses every muscle among a model's force elements, in file order. Other forces (actuators,
/// contact, ligaments) are skipped; an OpenSim muscle class not supported here (e.g.
/// RigidTendonMuscle, Schutte1993Muscle_Deprecated) is an error. Each muscle's parameters are
/// checked by building it (Thelen2003Muscle, Millard2012Muscle, DeGroote2016Muscle): errors
/// name the file, line and muscle.
std::vector<MuscleSpec> readMuscles(const ModelSpec& spec);

}  // namespace neuromech
