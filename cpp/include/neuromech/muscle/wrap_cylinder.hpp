#pragma once
/// @file wrap_cylinder.hpp
/// A straight segment wrapped over a cylinder, as OpenSim's WrapCylinder computes it (the SIMM
/// algorithm of Delp & Loan 1995): the cylinder's axis is the z axis of its frame W, centered on
/// W's origin, `length` long. Tangent points come from the tangent lines of the end points' axial
/// cross-sections, slid along the axis onto the plane through p1, p2 and the apex of the wrap;
/// the path on the surface is a helix from r1 to r2, of length sqrt((radius*angle)^2 + dz^2).
/// With several wraps on a path, OpenSim then slides r1 and r2 until the path is tangent to the
/// helix within 0.1 degree (`refineTangency`).
#include <Eigen/Core>

#include "neuromech/muscle/wrapping.hpp"

namespace neuromech {

/// Wraps p1 -> p2 (frame W [m]) over a cylinder of `radius` and `length` [m] on side `side`.
/// Unconstrained (side.sign == 0): wraps only where the segment passes within `radius` of the
/// axis segment (MandatoryWrap). Constrained: MandatoryWrap if so and an end point is on the
/// active side, Wrapped in the other cases OpenSim accepts. NoWrap when both tangent points are
/// beyond the cylinder's ends; InsideRadius when an end point is inside the infinite cylinder.
SegmentWrap wrapCylinder(double radius, double length, WrapSide side, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, bool refineTangency);

}  // namespace neuromech
