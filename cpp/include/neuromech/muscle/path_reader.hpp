#pragma once
/// @file path_reader.hpp
/// Reads muscle paths (OpenSim GeometryPath: PathPoint, ConditionalPathPoint, MovingPathPoint,
/// PathWrap) and wrap objects from the XML kept in a ModelSpec.
#include <string>
#include <vector>

#include "neuromech/multibody/model_spec.hpp"
#include "neuromech/muscle/path_spec.hpp"

namespace neuromech {

/// Parses the <GeometryPath> inside a force element's XML (`elementXml`, e.g. a whole
/// <Thelen2003Muscle>). `where` prefixes messages ("file.osim:123: muscle 'glmax1_r'").
/// Accepts the 4.x layout (socket_parent_frame, socket_coordinate, socket_x_coordinate, x_location)
/// and the 3.x one (body, coordinate, x_coordinate, XAttachment).
PathSpec readPathXml(const std::string& elementXml, const std::string& where);

/// Parses every wrap object of the model (ModelSpec::wrapObjects), with the body it is on.
std::vector<WrapObjectSpec> readWrapObjects(const ModelSpec& spec);

}  // namespace neuromech
