#pragma once
/// @file wrapping.hpp
/// Muscle paths over wrap surfaces (OpenSim's PathWrap over a WrapCylinder, WrapSphere or
/// WrapEllipsoid): what wrapping one straight segment over one surface gives, the surfaces resolved
/// on their bodies, and the path-level rules (OpenSim GeometryPath::applyWrapObjects) that choose
/// which segment of a path wraps and iterate over several wraps in sequence.
///
/// Frames: a surface's own frame W is placed in its body frame B by `bodyFromWrap` (X_BW, from
/// the wrap object's translation and body-fixed XYZ rotation). The per-shape functions
/// (wrap_cylinder.hpp, wrap_sphere.hpp, wrap_ellipsoid.hpp) work in W; the path-level functions in
/// ground. Tangent points are fixed on the surface's body for the purpose of the length, the
/// lengthening speed and the moment arms, as in OpenSim (PathWrapPoint). Lengths in meters.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "neuromech/multibody/data.hpp"
#include "neuromech/muscle/path_spec.hpp"

namespace neuromech {

/// Outcome of wrapping one straight segment over one surface, in OpenSim's order
/// (WrapObject::WrapAction).
enum class WrapStatus {
    NoWrap = 0,         ///< the segment does not wrap
    InsideRadius = 1,   ///< an end point is inside the surface
    Wrapped = 2,        ///< wraps, but another segment of the path may wrap with a smaller change
    MandatoryWrap = 3,  ///< wraps and must be used (the segment intersects the surface)
};

/// The half of a surface a path may wrap over (OpenSim `quadrant`): wrap-frame axis 0..2 and sign
/// +1/-1; sign 0 for "all".
struct WrapSide {
    int axis = 0;
    int sign = 0;
};

/// Parses an OpenSim quadrant: "all" ("ALL", "All", "Unassigned"), "+x"/"x"/"X"/"+X", "-x"/"-X",
/// and likewise for y and z. Throws std::invalid_argument prefixed by `where` otherwise.
WrapSide parseWrapQuadrant(const std::string& quadrant, const std::string& where);

/// How an ellipsoid wrap finds its wrapping plane (OpenSim PathWrap `method`; cylinders and
/// spheres ignore it).
enum class WrapMethod { Hybrid, Midpoint, Axial };

/// Parses "hybrid"/"Hybrid"/"HYBRID" (also "Unassigned"), "midpoint" and "axial" likewise.
/// Throws std::invalid_argument prefixed by `where` otherwise.
WrapMethod parseWrapMethod(const std::string& method, const std::string& where);

/// The wrap of one segment p1 -> p2 over one surface, in the surface frame W.
struct SegmentWrap {
    WrapStatus status = WrapStatus::NoWrap;
    Eigen::Vector3d r1 = Eigen::Vector3d::Zero();  ///< tangent point on the p1 side [m], frame W
    Eigen::Vector3d r2 = Eigen::Vector3d::Zero();  ///< tangent point on the p2 side [m], frame W
    double arcLength = 0.0;  ///< length of the path on the surface from r1 to r2 [m]
    /// Whether r1, r2 and arcLength are set: true for Wrapped and MandatoryWrap.
    bool wraps() const {
        return status == WrapStatus::Wrapped || status == WrapStatus::MandatoryWrap;
    }
};

/// A wrap object resolved against a model: shape, body and placement, size and side.
struct WrapSurface {
    std::string name;
    WrapObjectSpec::Shape shape = WrapObjectSpec::Shape::Cylinder;
    int body = 0;  ///< Model body index (0 = ground)
    Eigen::Isometry3d bodyFromWrap = Eigen::Isometry3d::Identity();  ///< X_BW
    double radius = 0.0;                                             ///< cylinder, sphere [m]
    double length = 0.0;  ///< cylinder, along W's z axis, centered on its origin [m]
    Eigen::Vector3d dimensions =
        Eigen::Vector3d::Zero();  ///< ellipsoid semi-axes along W's axes [m]
    WrapSide side;
    bool active = true;
};

/// Resolves a WrapObjectSpec: finds its body, checks the sizes and parses the quadrant. Throws
/// std::invalid_argument starting with `who` (e.g. "muscle 'TRIlong'") and naming the wrap
/// object: body not in the model, unsupported shape (WrapTorus), radius/length < 0, dimensions <=
/// 0.
WrapSurface resolveWrapSurface(const Model& model, const WrapObjectSpec& spec,
                               const std::string& who);

/// Wraps the segment p1 -> p2 (both in the surface frame W) over `surface`. `singleWrap` is true
/// when the path has a single PathWrap (OpenSim then skips the cylinder's tangency refinement).
SegmentWrap wrapSegment(const WrapSurface& surface, WrapMethod method, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& p2, bool singleWrap);

// ---------------------------------------------------------------------------------------------
// Path level

/// A path's use of a surface (a resolved PathWrapSpec).
struct PathWrapUse {
    int surface = 0;  ///< index into the surfaces handed to applyPathWraps
    /// 1-based range of path points (over all points, active or not) whose segments may wrap;
    /// < 1 means the first (begin) or the last (end) point.
    int rangeBegin = -1, rangeEnd = -1;
    WrapMethod method = WrapMethod::Hybrid;
};

/// One point of the current (wrapped) path: an active path point or a tangent point of a wrap.
/// Every point is fixed in `body` at `local` for the length, speed and moment arms.
///
/// `ground` is where OpenSim measures the point for lengths and directions. OpenSim 4.6 caches
/// Point::getLocationInGround per state and moving a PathWrapPoint does not refresh it, so a
/// tangent point keeps the location it had when it was first measured in the path computation:
/// with two or more wraps, whose tangent points move in later iterations, `ground` can differ
/// from `position` (where the point now is). OpenSim wraps the next segments from `position`,
/// takes velocities and force application points at `local`, and lengths, speed directions and
/// force directions from `ground`; neuromech does the same to give its numbers.
struct WrappedPathPoint {
    int body = 0;
    Eigen::Vector3d local = Eigen::Vector3d::Zero();     ///< in the body frame [m]
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< in ground, at `local` [m]
    Eigen::Vector3d ground = Eigen::Vector3d::Zero();    ///< in ground, as OpenSim measures it [m]
    int pathPoint = -1;      ///< index of the path point, or -1 for a tangent point
    int wrap = -1;           ///< tangent point: index of its PathWrapUse
    int surface = -1;        ///< tangent point: index of its surface
    bool second = false;     ///< tangent point r2 (after r1 along the path)
    double arcLength = 0.0;  ///< r2: length on the surface from r1 [m]; r1: 0
};

/// Whether the segment a -> b runs on a surface (both are tangent points of the same surface):
/// its length is b.arcLength, and it is fixed in that surface's body.
inline bool onSurface(const WrappedPathPoint& a, const WrappedPathPoint& b) {
    return a.surface >= 0 && a.surface == b.surface;
}

/// Length of a current path [m]: straight segments plus the arcs on the surfaces
/// (OpenSim GeometryPath::calcLengthAfterPathComputation).
double wrappedPathLength(const std::vector<WrappedPathPoint>& path);

/// Inserts the tangent points of the path's wraps into `path`, which holds the active path points
/// in order (pathPoint, body, local and position set at the pose in data), and sets every point's
/// `ground`. `active[j]` says whether path point j is active. OpenSim's rules
/// (GeometryPath::applyWrapObjects): each wrap considers the segments between the first and last
/// active points of its range; the first segment that must wrap (MandatoryWrap) wins, else the one
/// whose wrap lengthens the path least; with two or more wraps the sequence is repeated (each wrap
/// seeing the others' tangent points) up to 8 times until the length changes by less than 0.5 mm,
/// and the first two wraps are swapped once if the first did not wrap and the second found a point
/// inside its surface.
void applyPathWraps(const Model& model, const Data& data, const std::vector<WrapSurface>& surfaces,
                    const std::vector<PathWrapUse>& wraps, const std::vector<char>& active,
                    std::vector<WrappedPathPoint>& path);

}  // namespace neuromech
