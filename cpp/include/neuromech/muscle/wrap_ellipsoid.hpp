#pragma once
/// @file wrap_ellipsoid.hpp
/// A straight segment wrapped over an ellipsoid, as OpenSim's WrapEllipsoid computes it: the
/// ellipsoid has semi-axes `dimensions` along the axes of its frame W, centered on W's origin.
/// The path wraps only where the segment crosses the ellipsoid. A point c1 on the surface defines
/// the wrapping plane through p1, p2 and c1; r1 and r2 are the points of that plane's section
/// where the lines from p1 and p2 are tangent (found by a damped Gauss-Newton iteration), and
/// the path on the surface follows the section (up to 499 chords of about 1 mm).
/// c1 is the surface point closest to a point sv of the segment (Eberly's point-to-ellipsoid
/// distance, Graphics Gems IV): "axial" takes sv where the segment crosses the plane normal to
/// the axis most parallel to it (the "Frans" technique of OpenSim's source); "midpoint" takes
/// the middle of the chord; "hybrid" blends the axial point with the mean direction of a fan of
/// 298 closest-point directions along the chord by how parallel the segment is to that axis.
/// SIMM's algorithm (Delp & Loan 1995), not the obstacle-set method of Garner & Pandy 2000
/// (OpenSim's *Obst objects). The path is not a geodesic, so OpenSim's speed and moment arms
/// (tangent points fixed on the body) are not exactly the derivatives of its length.
#include <Eigen/Core>

#include "neuromech/muscle/wrapping.hpp"

namespace neuromech {

/// Wraps p1 -> p2 (frame W [m]) over an ellipsoid of semi-axes `dimensions` [m] (all > 0) on side
/// `side`. MandatoryWrap when the segment crosses the ellipsoid, NoWrap otherwise, InsideRadius
/// when an end point is inside. On a constrained side, c1 is moved to the active half, and a path
/// that would leave r1 or r2 the wrong way is wrapped the long way round.
/// The tangent points converge to a squared residual of 1e-8 (scaled frame), so they are exact
/// only to about 1e-6 m, and OpenSim's arithmetic is followed step by step to give its numbers.
/// One case is ill-posed in OpenSim itself: with "axial" on a constrained side whose axis is the
/// one most parallel to the segment, c1 lies on the dividing plane up to round-off and the sign of
/// that round-off decides where the tangent iteration starts (about 1e-6 m apart).
SegmentWrap wrapEllipsoid(const Eigen::Vector3d& dimensions, WrapSide side, WrapMethod method,
                          const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);

}  // namespace neuromech
