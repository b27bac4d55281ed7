#pragma once
/// @file wrap_sphere.hpp
/// A straight segment wrapped over a sphere, as OpenSim's WrapSphere computes it: the sphere is
/// centered on the origin of its frame W. The path wraps only where the segment crosses the
/// sphere; r1 and r2 are the tangent points, in the plane through p1, p2 and the center, and the
/// path on the surface is the great-circle arc between them.
#include <Eigen/Core>

#include "neuromech/muscle/wrapping.hpp"

namespace neuromech {

/// Wraps p1 -> p2 (frame W [m]) over a sphere of `radius` [m] on side `side`. Wrapped when the
/// segment crosses the sphere (MandatoryWrap if constrained and it crosses while an end point
/// is on the active side); NoWrap otherwise; InsideRadius when an end point is inside.
/// As in OpenSim, a far-side wrap (a constrained path taken the long way round) has the arc
/// length -radius*(2*pi - angle), negative. When the segment passes within 1e-5 (relative) of
/// the center, where OpenSim's plane is undefined (it returns NaN), a plane containing the
/// segment and the axis most normal to it is used.
SegmentWrap wrapSphere(double radius, WrapSide side, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& p2);

}  // namespace neuromech
