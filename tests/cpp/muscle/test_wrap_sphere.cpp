// Tests of wrap_sphere.hpp: a segment over a sphere at known geometry (two tangent lengths plus the
// great-circle arc, in any orientation), the statuses, the derivative of the length with respect to
// an end point, OpenSim's quadrant rules (including its negative far-side arc), and the degenerate
// segment through the center.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "neuromech/muscle/wrap_sphere.hpp"

using namespace neuromech;
using V3 = Eigen::Vector3d;

namespace {

double pathLength(const V3& p1, const V3& p2, const SegmentWrap& w) {
    return (w.r1 - p1).norm() + w.arcLength + (p2 - w.r2).norm();
}

// The shortest path over a sphere of radius r from p1 to p2 (both outside, segment crossing it):
// in the plane through p1, p2 and the center, tangents plus the arc between the tangent points.
double geodesic(double r, const V3& p1, const V3& p2) {
    const double d1 = p1.norm(), d2 = p2.norm();
    const double angle = std::acos(p1.dot(p2) / (d1 * d2));
    return std::sqrt(d1 * d1 - r * r) + std::sqrt(d2 * d2 - r * r) +
           r * (angle - std::acos(r / d1) - std::acos(r / d2));
}

}  // namespace

TEST(WrapSphere, WrapIsTwoTangentsPlusTheGreatCircleArcInAnyOrientation) {
    const double r = 0.03;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 20; ++k) {
        const Eigen::Matrix3d R =
            Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
        const V3 p1 = R * V3(-0.09, 0.01 * (1 + u(rng)), 0.0),
                 p2 = R * V3(0.07, 0.01 * (1 + u(rng)), 0.0);
        const SegmentWrap w = wrapSphere(r, WrapSide{}, p1, p2);
        ASSERT_EQ(w.status, WrapStatus::Wrapped);
        EXPECT_NEAR(w.r1.norm(), r, 1e-15);
        EXPECT_NEAR(w.r2.norm(), r, 1e-15);
        EXPECT_NEAR((w.r1 - p1).dot(w.r1), 0.0, 1e-15);  // tangent
        EXPECT_NEAR((w.r2 - p2).dot(w.r2), 0.0, 1e-15);
        EXPECT_NEAR(w.arcLength, r * std::acos(w.r1.dot(w.r2) / (r * r)), 1e-15);
        EXPECT_NEAR(pathLength(p1, p2, w), geodesic(r, p1, p2), 1e-14);
    }
}

TEST(WrapSphere, LengthDerivativeIsTheUnitVectorFromTheTangentPoint) {
    const double r = 0.03, h = 1e-7;
    const V3 p1(-0.08, 0.012, 0.02), p2(0.07, 0.004, -0.015);
    const SegmentWrap w = wrapSphere(r, WrapSide{}, p1, p2);
    ASSERT_TRUE(w.wraps());
    const V3 g1 = (p1 - w.r1).normalized(), g2 = (p2 - w.r2).normalized();
    for (int a = 0; a < 3; ++a) {
        const V3 e = V3::Unit(a) * h;
        const double d1 = (pathLength(p1 + e, p2, wrapSphere(r, {}, p1 + e, p2)) -
                           pathLength(p1 - e, p2, wrapSphere(r, {}, p1 - e, p2))) /
                          (2 * h);
        const double d2 = (pathLength(p1, p2 + e, wrapSphere(r, {}, p1, p2 + e)) -
                           pathLength(p1, p2 - e, wrapSphere(r, {}, p1, p2 - e))) /
                          (2 * h);
        EXPECT_NEAR(d1, g1[a], 1e-7);
        EXPECT_NEAR(d2, g2[a], 1e-7);
    }
}

TEST(WrapSphere, Statuses) {
    const double r = 0.03;
    // Misses the sphere; would cross it only beyond an end point; an end point inside.
    EXPECT_EQ(wrapSphere(r, {}, V3(-0.1, 0.04, 0), V3(0.1, 0.04, 0)).status, WrapStatus::NoWrap);
    EXPECT_EQ(wrapSphere(r, {}, V3(0.05, 0.001, 0), V3(0.1, 0.002, 0)).status, WrapStatus::NoWrap);
    EXPECT_EQ(wrapSphere(r, {}, V3(0.01, 0.0, 0), V3(0.1, 0.002, 0)).status,
              WrapStatus::InsideRadius);
}

TEST(WrapSphere, QuadrantRules) {
    const double r = 0.03;
    const V3 p1(-0.08, 0.005, 0.0), p2(0.08, 0.005, 0.0);
    // End points on the active (+y) side, crossing: mandatory, over +y, the short way.
    const SegmentWrap plus = wrapSphere(r, WrapSide{1, 1}, p1, p2);
    ASSERT_EQ(plus.status, WrapStatus::MandatoryWrap);
    EXPECT_GT(plus.r1.y(), 0.0);
    EXPECT_NEAR(pathLength(p1, p2, plus), geodesic(r, p1, p2), 1e-14);
    // Active side -y with both end points on +y: the path goes round the -y side, the long way,
    // still tangent at both ends.
    const SegmentWrap minus = wrapSphere(r, WrapSide{1, -1}, p1, p2);
    ASSERT_EQ(minus.status, WrapStatus::Wrapped);
    EXPECT_LT(minus.r1.y(), 0.0);
    EXPECT_LT(minus.r2.y(), 0.0);
    EXPECT_NEAR((minus.r1 - p1).dot(minus.r1), 0.0, 1e-15);
    EXPECT_NEAR((minus.r2 - p2).dot(minus.r2), 0.0, 1e-15);
    EXPECT_GT(pathLength(p1, p2, minus), pathLength(p1, p2, plus) + 0.001);
    // An end point on the active side and the segment crossing the sphere: a mandatory wrap.
    EXPECT_EQ(wrapSphere(r, WrapSide{1, -1}, V3(-0.08, -0.001, 0), V3(0.08, -0.001, 0.0001)).status,
              WrapStatus::MandatoryWrap);
    EXPECT_EQ(wrapSphere(r, WrapSide{1, 1}, V3(-0.08, -0.02, 0), V3(0.08, 0.02, 0)).status,
              WrapStatus::MandatoryWrap);
}

TEST(WrapSphere, SegmentThroughTheCenterStillWrapsOnTheSurface) {
    // OpenSim's plane is undefined here (it returns NaN); neuromech picks a plane through the line.
    const double r = 0.03;
    const V3 p1(-0.08, 0.0, 0.0), p2(0.08, 0.0, 0.0);
    const SegmentWrap w = wrapSphere(r, {}, p1, p2);
    ASSERT_TRUE(w.wraps());
    EXPECT_TRUE(w.r1.allFinite() && w.r2.allFinite());
    EXPECT_NEAR(w.r1.norm(), r, 1e-15);
    EXPECT_NEAR(pathLength(p1, p2, w), geodesic(r, V3(-0.08, 1e-12, 0), V3(0.08, 1e-12, 0)), 1e-9);
}
