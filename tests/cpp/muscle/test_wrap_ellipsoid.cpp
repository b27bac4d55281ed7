// Tests of wrap_ellipsoid.hpp: an ellipsoid with equal semi-axes is a sphere (the path must be the
// great-circle one, up to the tangent-point tolerance and the 1 mm chords); tangent points lie on
// the surface with tangent straight parts for every method; statuses; quadrants; the length's
// derivative with respect to an end point is close to the unit vector from its tangent point (not
// exact: the path is not a geodesic).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "neuromech/muscle/wrap_ellipsoid.hpp"
#include "neuromech/muscle/wrap_sphere.hpp"

using namespace neuromech;
using V3 = Eigen::Vector3d;

namespace {

double pathLength(const V3& p1, const V3& p2, const SegmentWrap& w) {
    return (w.r1 - p1).norm() + w.arcLength + (p2 - w.r2).norm();
}

// (x/a)^2 + (y/b)^2 + (z/c)^2 - 1.
double surface(const V3& dims, const V3& p) { return p.cwiseQuotient(dims).squaredNorm() - 1.0; }

// Outward normal of the ellipsoid at a surface point.
V3 normal(const V3& dims, const V3& p) {
    return p.cwiseQuotient(dims.cwiseProduct(dims)).normalized();
}

}  // namespace

TEST(WrapEllipsoid, EqualSemiAxesGiveTheSphereWrap) {
    const double r = 0.03;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (WrapMethod m : {WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial}) {
        for (int k = 0; k < 10; ++k) {
            const Eigen::Matrix3d R =
                Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
            const V3 p1 = R * V3(-0.09, 0.012 * (1 + u(rng)), 0.0),
                     p2 = R * V3(0.08, 0.012 * (1 + u(rng)), 0.0);
            const SegmentWrap e = wrapEllipsoid(V3::Constant(r), WrapSide{}, m, p1, p2);
            const SegmentWrap s = wrapSphere(r, WrapSide{}, p1, p2);
            ASSERT_EQ(e.status, WrapStatus::MandatoryWrap);
            ASSERT_TRUE(s.wraps());
            // Tangent points within the iteration's tolerance (squared residual 1e-8 in a frame
            // scaled by 1/r): about 1e-4 r.
            EXPECT_LT((e.r1 - s.r1).norm(), 2e-4 * r);
            EXPECT_LT((e.r2 - s.r2).norm(), 2e-4 * r);
            // Length: chords of ~1 mm under the arc and the tangent-point error (second order).
            EXPECT_NEAR(pathLength(p1, p2, e), pathLength(p1, p2, s), 2e-6);
        }
    }
}

TEST(WrapEllipsoid, TangentPointsAreOnTheSurfaceAndTangent) {
    const V3 dims(0.035, 0.02, 0.025);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int wrapped = 0;
    for (int k = 0; k < 60; ++k) {
        const V3 p1(-0.07 + 0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
        const V3 p2(0.06 + 0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
        for (WrapMethod m : {WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial}) {
            const SegmentWrap w = wrapEllipsoid(dims, WrapSide{}, m, p1, p2);
            if (!w.wraps()) continue;
            ++wrapped;
            EXPECT_NEAR(surface(dims, w.r1), 0.0, 1e-3);
            EXPECT_NEAR(surface(dims, w.r2), 0.0, 1e-3);
            EXPECT_NEAR((p1 - w.r1).normalized().dot(normal(dims, w.r1)), 0.0, 1e-3);
            EXPECT_NEAR((p2 - w.r2).normalized().dot(normal(dims, w.r2)), 0.0, 1e-3);
            // The surface path is at least the chord and at most half the circumference-ish.
            EXPECT_GE(w.arcLength, (w.r1 - w.r2).norm() - 1e-12);
            EXPECT_LT(w.arcLength, 0.1);
            EXPECT_GT(pathLength(p1, p2, w), (p1 - p2).norm());
        }
    }
    EXPECT_GT(wrapped, 100);
}

TEST(WrapEllipsoid, LengthDerivativeIsCloseToTheUnitVectorFromTheTangentPoint) {
    const V3 dims(0.035, 0.02, 0.025);
    const V3 p1(-0.07, 0.006, 0.004), p2(0.065, 0.003, -0.005);
    const double h = 1e-5;
    const SegmentWrap w = wrapEllipsoid(dims, WrapSide{}, WrapMethod::Hybrid, p1, p2);
    ASSERT_TRUE(w.wraps());
    const V3 g1 = (p1 - w.r1).normalized();
    for (int a = 0; a < 3; ++a) {
        const V3 e = V3::Unit(a) * h;
        const double d1 =
            (pathLength(p1 + e, p2, wrapEllipsoid(dims, {}, WrapMethod::Hybrid, p1 + e, p2)) -
             pathLength(p1 - e, p2, wrapEllipsoid(dims, {}, WrapMethod::Hybrid, p1 - e, p2))) /
            (2 * h);
        EXPECT_NEAR(d1, g1[a], 0.02) << "axis " << a;
    }
}

TEST(WrapEllipsoid, Statuses) {
    const V3 dims(0.035, 0.02, 0.025);
    EXPECT_EQ(
        wrapEllipsoid(dims, {}, WrapMethod::Hybrid, V3(-0.1, 0.03, 0), V3(0.1, 0.03, 0)).status,
        WrapStatus::NoWrap);
    EXPECT_EQ(
        wrapEllipsoid(dims, {}, WrapMethod::Hybrid, V3(0.04, 0.001, 0), V3(0.1, 0.002, 0)).status,
        WrapStatus::NoWrap);
    EXPECT_EQ(wrapEllipsoid(dims, {}, WrapMethod::Hybrid, V3(0.01, 0, 0), V3(0.1, 0.002, 0)).status,
              WrapStatus::InsideRadius);
    // End points in line with the center (same side): no wrap.
    EXPECT_EQ(
        wrapEllipsoid(dims, {}, WrapMethod::Hybrid, V3(0.05, 0.01, 0), V3(0.1, 0.02, 0)).status,
        WrapStatus::NoWrap);
}

TEST(WrapEllipsoid, QuadrantKeepsThePathOnTheActiveHalf) {
    const V3 dims(0.035, 0.02, 0.025);
    const V3 p1(-0.07, 0.003, 0.001), p2(0.065, 0.002, -0.001);
    const SegmentWrap plus = wrapEllipsoid(dims, WrapSide{1, 1}, WrapMethod::Hybrid, p1, p2);
    const SegmentWrap minus = wrapEllipsoid(dims, WrapSide{1, -1}, WrapMethod::Hybrid, p1, p2);
    ASSERT_TRUE(plus.wraps());
    ASSERT_TRUE(minus.wraps());
    EXPECT_GT(plus.r1.y(), 0.0);
    EXPECT_GT(plus.r2.y(), 0.0);
    EXPECT_LT(minus.r1.y(), 0.0);
    EXPECT_LT(minus.r2.y(), 0.0);
    EXPECT_GT(pathLength(p1, p2, minus), pathLength(p1, p2, plus));
}
