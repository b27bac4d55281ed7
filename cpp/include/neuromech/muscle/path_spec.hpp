#pragma once
/// @file path_spec.hpp
/// The geometry of a muscle-tendon path as an .osim file gives it (OpenSim GeometryPath): an
/// ordered set of path points on bodies, some active only in a coordinate range (conditional),
/// some moving with coordinates, and wrap objects the path may wrap over. SI units, radians.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "neuromech/multibody/function.hpp"

namespace neuromech {

/// A point of a path, fixed in a body frame unless conditional or moving.
struct PathPointSpec {
    enum class Kind { Fixed, Conditional, Moving };
    std::string name;
    Kind kind = Kind::Fixed;
    std::string body;  ///< body the point is on
    Eigen::Vector3d location =
        Eigen::Vector3d::Zero();  ///< in the body frame [m] (Fixed, Conditional)
    /// Conditional: active while rangeMin <= coordinate <= rangeMax.
    std::string coordinate;
    double rangeMin = 0.0, rangeMax = 0.0;
    /// Moving: location components as functions of one coordinate each (empty name = constant).
    std::string xCoordinate, yCoordinate, zCoordinate;
    FunctionSpec xLocation, yLocation, zLocation;
    int line = 0;
};

/// A wrap object attached to a body (OpenSim WrapCylinder, WrapSphere, WrapEllipsoid, WrapTorus).
struct WrapObjectSpec {
    enum class Shape { Cylinder, Sphere, Ellipsoid, Torus };
    std::string name;
    Shape shape = Shape::Cylinder;
    std::string body;
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();      ///< in the body frame [m]
    Eigen::Vector3d xyzBodyRotation = Eigen::Vector3d::Zero();  ///< body-fixed XYZ [rad]
    double radius = 0.0;                                        ///< cylinder/sphere [m]
    double length = 0.0;                                        ///< cylinder [m]
    Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();       ///< ellipsoid semi-axes [m]
    double innerRadius = 0.0, outerRadius = 0.0;                ///< torus [m]
    std::string quadrant = "all";  ///< "all", "+x", "-x", "+y", "-y", "+z", "-z"
    bool active = true;
    int line = 0;
};

/// Use of a wrap object by a path (OpenSim PathWrap).
struct PathWrapSpec {
    std::string wrapObject;              ///< name of a WrapObjectSpec on some body
    std::string method = "hybrid";       ///< "hybrid", "midpoint", "axial"
    int rangeBegin = -1, rangeEnd = -1;  ///< 1-based path-point range; -1 = whole path
};

/// A whole path.
struct PathSpec {
    std::vector<PathPointSpec> points;
    std::vector<PathWrapSpec> wraps;
};

}  // namespace neuromech
