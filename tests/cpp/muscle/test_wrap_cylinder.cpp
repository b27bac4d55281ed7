// Tests of wrap_cylinder.hpp: a segment over a cylinder at known geometry (length = two tangent
// lengths + radius * arc, tangent points on the surface with tangent straight parts), the
// statuses (misses, inside, beyond the ends, quadrants), the derivative of the length with respect
// to an end point (the unit vector from its tangent point: the envelope theorem that makes the
// fixed-tangent-point speeds and moment arms exact), and the helical case.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "neuromech/muscle/wrap_cylinder.hpp"

using namespace neuromech;
using V3 = Eigen::Vector3d;

namespace {

constexpr double kPi = 3.14159265358979323846;
const WrapSide kAll{0, 0};

// Length of the path p1 -> r1 -> (arc) -> r2 -> p2.
double pathLength(const V3& p1, const V3& p2, const SegmentWrap& w) {
    return (w.r1 - p1).norm() + w.arcLength + (p2 - w.r2).norm();
}

// Analytic planar wrap (z = 0) over a circle of radius r centred on the origin, the path going
// round the +y side from p1 = (-x, y) to p2 = (x, y), both at distance D from the axis:
// 2 sqrt(D^2 - r^2) + r (pi - 2 atan2(y, x) - 2 acos(r / D)).
double planarLength(double r, double x, double y) {
    const double D = std::hypot(x, y);
    return 2.0 * std::sqrt(D * D - r * r) +
           r * (kPi - 2.0 * std::atan2(y, x) - 2.0 * std::acos(r / D));
}

}  // namespace

TEST(WrapCylinder, PlanarWrapIsTwoTangentsPlusTheArc) {
    const double r = 0.02;
    for (double y : {0.3 * r, 0.0 + 1e-3 * r, 0.7 * r}) {
        const V3 p1(-3 * r, y, 0.0), p2(3 * r, y, 0.0);
        for (bool refine : {false, true}) {
            const SegmentWrap w = wrapCylinder(r, 10 * r, kAll, p1, p2, refine);
            ASSERT_EQ(w.status, WrapStatus::MandatoryWrap) << "y = " << y;
            EXPECT_NEAR(pathLength(p1, p2, w), planarLength(r, 3 * r, y), 1e-14);
            // Tangent points on the surface, in the plane, on the +y side, tangent straight parts.
            for (const V3& t : {w.r1, w.r2}) {
                EXPECT_NEAR(std::hypot(t.x(), t.y()), r, 1e-15);
                EXPECT_NEAR(t.z(), 0.0, 1e-15);
                EXPECT_GT(t.y(), 0.0);
            }
            EXPECT_NEAR((w.r1 - p1).dot(V3(w.r1.x(), w.r1.y(), 0)), 0.0, 1e-15);
            EXPECT_NEAR((w.r2 - p2).dot(V3(w.r2.x(), w.r2.y(), 0)), 0.0, 1e-15);
        }
    }
}

TEST(WrapCylinder, SymmetricWrapBelowTheAxisGoesRoundTheNearSide) {
    const double r = 0.01;
    const V3 p1(-0.05, -0.004, 0.0), p2(0.05, -0.004, 0.0);
    const SegmentWrap w = wrapCylinder(r, 0.1, kAll, p1, p2, false);
    ASSERT_TRUE(w.wraps());
    EXPECT_LT(w.r1.y(), 0.0);
    EXPECT_LT(w.r2.y(), 0.0);
    EXPECT_NEAR(pathLength(p1, p2, w), planarLength(r, 0.05, 0.004), 1e-14);
}

TEST(WrapCylinder, LengthDerivativeIsTheUnitVectorFromTheTangentPoint) {
    // Planar and slanted segments: dL/dp1 = (p1 - r1)/|p1 - r1| (and likewise for p2).
    const double r = 0.015, h = 1e-7;
    const V3 cases[][2] = {{V3(-0.06, 0.004, 0.0), V3(0.05, 0.002, 0.0)},
                           {V3(-0.05, 0.003, -0.01), V3(0.045, 0.006, 0.012)}};
    for (const auto& c : cases) {
        const V3 p1 = c[0], p2 = c[1];
        const SegmentWrap w = wrapCylinder(r, 0.2, kAll, p1, p2, true);
        ASSERT_TRUE(w.wraps());
        const V3 g1 = (p1 - w.r1).normalized(), g2 = (p2 - w.r2).normalized();
        for (int a = 0; a < 3; ++a) {
            const V3 e = V3::Unit(a) * h;
            const double d1 =
                (pathLength(p1 + e, p2, wrapCylinder(r, 0.2, kAll, p1 + e, p2, true)) -
                 pathLength(p1 - e, p2, wrapCylinder(r, 0.2, kAll, p1 - e, p2, true))) /
                (2 * h);
            const double d2 =
                (pathLength(p1, p2 + e, wrapCylinder(r, 0.2, kAll, p1, p2 + e, true)) -
                 pathLength(p1, p2 - e, wrapCylinder(r, 0.2, kAll, p1, p2 - e, true))) /
                (2 * h);
            // Planar: exact up to the difference quotient; slanted: within the 0.1-degree tangency.
            const double tol = c[0].z() == 0.0 ? 1e-7 : 2e-3;
            EXPECT_NEAR(d1, g1[a], tol) << "axis " << a;
            EXPECT_NEAR(d2, g2[a], tol) << "axis " << a;
        }
    }
}

TEST(WrapCylinder, HelicalWrapIsCloseToTheUnrolledGeodesic) {
    // The shortest path over a cylinder unrolls into a straight line: its length is
    // sqrt(Lxy^2 + dz^2) with Lxy the planar length of the projection. OpenSim's construction with
    // the 0.1-degree tangency refinement comes within a small fraction of that.
    const double r = 0.02;
    const V3 p1(-0.06, 0.006, -0.02), p2(0.06, 0.006, 0.02);
    const double geodesic = std::hypot(planarLength(r, 0.06, 0.006), 0.04);
    const SegmentWrap w = wrapCylinder(r, 0.2, kAll, p1, p2, true);
    ASSERT_TRUE(w.wraps());
    EXPECT_NEAR(std::hypot(w.r1.x(), w.r1.y()), r, 1e-12);
    EXPECT_NEAR(std::hypot(w.r2.x(), w.r2.y()), r, 1e-12);
    EXPECT_GE(pathLength(p1, p2, w), geodesic - 1e-12);  // a path over the surface is never shorter
    EXPECT_NEAR(pathLength(p1, p2, w), geodesic, 1e-5 * geodesic);
}

TEST(WrapCylinder, Statuses) {
    const double r = 0.02;
    // Misses: the segment passes farther than r from the axis.
    EXPECT_EQ(wrapCylinder(r, 0.1, kAll, V3(-0.1, 0.03, 0), V3(0.1, 0.03, 0), false).status,
              WrapStatus::NoWrap);
    // Crosses the axis line but not between its end points (t outside (0, 1)).
    EXPECT_EQ(wrapCylinder(r, 0.1, kAll, V3(0.05, 0.0, 0.0), V3(0.1, 0.001, 0.0), false).status,
              WrapStatus::NoWrap);
    // An end point inside.
    EXPECT_EQ(wrapCylinder(r, 0.1, kAll, V3(-0.01, 0.0, 0), V3(0.1, 0.001, 0), false).status,
              WrapStatus::InsideRadius);
    // Beyond the cylinder's ends: the tangent points fall outside |z| <= length/2.
    EXPECT_EQ(wrapCylinder(r, 0.1, kAll, V3(-0.1, 0.005, 0.3), V3(0.1, 0.005, 0.3), false).status,
              WrapStatus::NoWrap);
}

TEST(WrapCylinder, QuadrantChoosesTheSide) {
    // The segment crosses the cylinder just above the axis: with quadrant +y it must wrap over +y;
    // with quadrant -y (both end points on the inactive side: a wrap that may compete with other
    // segments) it goes round the -y side, the long way.
    const double r = 0.02;
    const V3 p1(-0.06, 0.002, 0.0), p2(0.06, 0.002, 0.0);
    const SegmentWrap plus = wrapCylinder(r, 0.2, WrapSide{1, 1}, p1, p2, false);
    const SegmentWrap minus = wrapCylinder(r, 0.2, WrapSide{1, -1}, p1, p2, false);
    ASSERT_EQ(plus.status, WrapStatus::MandatoryWrap);
    ASSERT_EQ(minus.status, WrapStatus::Wrapped);
    EXPECT_GT(plus.r1.y(), 0.0);
    EXPECT_GT(plus.r2.y(), 0.0);
    EXPECT_LT(minus.r1.y(), 0.0);
    EXPECT_LT(minus.r2.y(), 0.0);
    EXPECT_NEAR(pathLength(p1, p2, plus), planarLength(r, 0.06, 0.002), 1e-14);
    EXPECT_NEAR(pathLength(p1, p2, minus), planarLength(r, 0.06, -0.002), 1e-14);
    // Both end points on the inactive side and the segment far from the cylinder: OpenSim still
    // reports a (non-mandatory) wrap, round the active side.
    const SegmentWrap far =
        wrapCylinder(r, 0.2, WrapSide{1, 1}, V3(-0.06, -0.05, 0), V3(0.06, -0.05, 0), false);
    EXPECT_EQ(far.status, WrapStatus::Wrapped);
}
