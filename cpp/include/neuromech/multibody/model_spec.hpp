#pragma once
/// @file model_spec.hpp
/// A plain, editable description of a musculoskeletal model: what an .osim file says, before it is
/// built into a Simbody system. The .osim reader fills it, the default-model builder writes it,
/// scaling edits it, and Model::build() turns it into an immutable Model. SI units, radians.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "neuromech/multibody/function.hpp"

namespace neuromech {

/// A rigid body. Inertia is about the mass center, expressed in the body frame [kg m^2].
struct BodySpec {
    std::string name;
    double mass = 0.0;                                     ///< [kg], >= 0
    Eigen::Vector3d massCenter = Eigen::Vector3d::Zero();  ///< in the body frame [m]
    /// Ixx, Iyy, Izz, Ixy, Ixz, Iyz about the mass center [kg m^2] (OpenSim's order).
    Eigen::Matrix<double, 6, 1> inertia = Eigen::Matrix<double, 6, 1>::Zero();
    int line = 0;  ///< source line in the .osim file (0 if built in code)
};

/// A frame fixed to a body (OpenSim PhysicalOffsetFrame), or the body frame itself.
struct FrameSpec {
    std::string name;
    std::string body;  ///< the body (or "ground") this frame is fixed to
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< origin in the body frame [m]
    Eigen::Vector3d orientation = Eigen::Vector3d::Zero();  ///< body-fixed X-Y-Z angles [rad]
};

/// A generalized coordinate of a joint.
struct CoordinateSpec {
    std::string name;
    double defaultValue = 0.0;  ///< [rad] or [m]
    double defaultSpeed = 0.0;  ///< [rad/s] or [m/s]
    double rangeMin = -1e300, rangeMax = 1e300;
    bool clamped = false;
    bool locked = false;
    bool prescribed = false;
    FunctionSpec prescribedFunction;  ///< f(t) when prescribed
    bool rotational = true;           ///< motion type, for degree conversion at I/O
    int line = 0;
};

/// One of the six axes of an OpenSim SpatialTransform: motion along/about `axis` equal to
/// `function(coordinate)`; an axis with no coordinate is a constant.
struct TransformAxisSpec {
    std::vector<std::string> coordinates;  ///< 0 or 1 coordinate names
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
    FunctionSpec function;
};

/// Joint types understood by the builder (OpenSim names).
enum class JointType { Weld, Pin, Slider, Ball, Free, Universal, Planar, Gimbal, Custom };

/// A joint between a parent frame and a child frame.
struct JointSpec {
    std::string name;
    JointType type = JointType::Weld;
    FrameSpec parentFrame;                    ///< fixed to the parent body
    FrameSpec childFrame;                     ///< fixed to the child body
    std::vector<CoordinateSpec> coordinates;  ///< in mobility order
    TransformAxisSpec spatialTransform[6];    ///< Custom only: rotation1..3, translation1..3
    int line = 0;
};

/// q_dependent = f(q_independent) (OpenSim CoordinateCouplerConstraint).
struct CouplerSpec {
    std::string name;
    std::string dependentCoordinate;
    std::vector<std::string> independentCoordinates;
    FunctionSpec function;
    bool enabled = true;
    int line = 0;
};

/// A point fixed on a body, tracked in motion capture.
struct MarkerSpec {
    std::string name;
    std::string body;
    Eigen::Vector3d location = Eigen::Vector3d::Zero();  ///< in the body frame [m]
    bool fixed = false;
    int line = 0;
};

/// An element read from the file but built by a later module (muscles, contact, actuators):
/// kept as its XML text so those modules parse it.
struct RawElementSpec {
    std::string type;  ///< XML tag, e.g. "Thelen2003Muscle"
    std::string name;
    std::string xml;  ///< the element's serialized XML
    int line = 0;
};

/// The whole model description.
struct ModelSpec {
    std::string name;
    std::string sourceFile;  ///< path it was read from, for messages ("" if built in code)
    int formatVersion = 40600;
    Eigen::Vector3d gravity{0.0, -9.80665, 0.0};  ///< [m/s^2] in ground
    std::vector<BodySpec> bodies;                 ///< not including ground
    std::vector<JointSpec> joints;
    std::vector<CouplerSpec> couplers;
    std::vector<MarkerSpec> markers;
    std::vector<RawElementSpec> forces;  ///< ForceSet entries (muscles, contact, actuators)
    std::vector<RawElementSpec> contactGeometry;
    std::vector<RawElementSpec> wrapObjects;  ///< WrapObjectSet entries, with `name` = body name
    std::vector<std::string> warnings;        ///< non-fatal issues found while reading

    /// Index of the body named `name`, or -1 (ground is -1 too: use isGround()).
    int findBody(const std::string& name) const;
    /// Pointer to the coordinate named `name`, or nullptr.
    CoordinateSpec* findCoordinate(const std::string& name);
    const CoordinateSpec* findCoordinate(const std::string& name) const;
};

}  // namespace neuromech
