#include "neuromech/muscle/wrap_sphere.hpp"

#include <cmath>
#include <limits>

namespace neuromech {

namespace {

using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();

int sign(double a) { return a >= 0.0 ? 1 : -1; }

double normalizeOrZero(const V3& v, V3& out) {
    const double n = v.norm();
    if (n >= kEps)
        out = v * (1.0 / n);
    else
        out.setZero();
    return n;
}

// Tangent points a, b of the lines from p to the sphere (center at the origin) in the plane of
// unit normal n through p and the center.
void tangentCandidates(double radius, const V3& p, const V3& n, V3& a, V3& b) {
    V3 y;
    normalizeOrZero(-p, y);
    const V3 z = n.cross(y);
    const double dist = p.norm();
    const double angle = std::asin(radius / dist);
    const double reach = dist * std::cos(angle);
    // The direction to the tangent point: y turned by -/+ angle about n (OpenSim's R_x(angle)).
    a = p + (std::cos(angle) * y - std::sin(angle) * z) * reach;
    b = p + (std::cos(angle) * y + std::sin(angle) * z) * reach;
}

}  // namespace

SegmentWrap wrapSphere(double radius, WrapSide side, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& p2) {
    SegmentWrap out;
    const int ax = side.axis, sg = side.sign;
    WrapStatus status = WrapStatus::Wrapped;
    bool farSide = false;

    if (p1.norm() < radius || p2.norm() < radius) {
        out.status = WrapStatus::InsideRadius;
        return out;
    }
    // Crossing of the line p2 + l (p1 - p2) with the sphere: both roots inside (0, 1).
    const V3 ri = p1 - p2, mp = -p2;
    const double a = ri.dot(ri), b = -2.0 * mp.dot(ri), c = mp.dot(mp) - radius * radius;
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return out;
    const double l1 = (-b + std::sqrt(disc)) / (2.0 * a), l2 = (-b - std::sqrt(disc)) / (2.0 * a);
    if (!(0.0 < l1 && l1 < 1.0) || !(0.0 < l2 && l2 < 1.0)) return out;
    if (l1 < l2) return out;

    V3 p1p2, np2;
    normalizeOrZero(p1 - p2, p1p2);
    normalizeOrZero(p2, np2);
    V3 hp2 = p1p2.cross(np2);
    if (hp2.norm() < 0.00001) {
        // The line passes through the center: OpenSim's plane is undefined (it reuses the previous
        // wrap's tangent points, NaN). Take the plane containing the line and the wrap-frame
        // axis most normal to it.
        int k = 0;
        for (int i = 1; i < 3; ++i)
            if (std::abs(p1p2[i]) < std::abs(p1p2[k])) k = i;
        hp2 = p1p2.cross(V3::Unit(k));
    }
    V3 n;
    normalizeOrZero(hp2, n);
    V3 r1a, r1b, r2a, r2b;
    tangentCandidates(radius, p1, n, r1a, r1b);
    tangentCandidates(radius, p2, n, r2a, r2b);

    V3 r1am, r1bm, r2am, r2bm;
    normalizeOrZero(r1a, r1am);
    normalizeOrZero(r1b, r1bm);
    normalizeOrZero(r2a, r2am);
    normalizeOrZero(r2b, r2bm);
    // The shortest combination; the other candidates are kept for a flip.
    V3 r1, r2, other1, other2;
    const double j1 = r1am.dot(r2am), j2 = r1am.dot(r2bm), j3 = r1bm.dot(r2am), j4 = r1bm.dot(r2bm);
    if (j1 > j2 && j1 > j3 && j1 > j4) {
        r1 = r1a, r2 = r2a, other1 = r1b, other2 = r2b;
    } else if (j2 > j3 && j2 > j4) {
        r1 = r1a, r2 = r2b, other1 = r1b, other2 = r2a;
    } else if (j3 > j4) {
        r1 = r1b, r2 = r2a, other1 = r1a, other2 = r2b;
    } else {
        r1 = r1b, r2 = r2b, other1 = r1a, other2 = r2a;
    }

    if (sg != 0) {
        if (sign(p1[ax]) == sg || sign(p2[ax]) == sg) {
            // Closest point of the line to the center; tt along p1 -> p2.
            const double mag = p1.norm();
            V3 v1;
            normalizeOrZero(-p1, v1);
            double tt = v1.dot(p1p2) * mag;
            const V3 mm = p1 + tt * p1p2;
            tt = -tt;  // p1p2 points from p2 to p1
            if (mm.squaredNorm() < radius * radius && tt > 0.0 && tt < 1.0)
                status = WrapStatus::MandatoryWrap;
            else if (sign(p1[ax]) != sign(p2[ax]) && sign(mm[ax]) != sg)
                status = WrapStatus::Wrapped;
            else
                return SegmentWrap{};  // NoWrap
        }
        if (sign(p1[ax]) != sg || sign(p2[ax]) != sg) {
            V3 wrapAxis = V3::Zero();
            wrapAxis[ax] = sg;
            // The tangent points facing the center as seen from the end points.
            V3 sumMuscle;
            normalizeOrZero(-p1 - p2, sumMuscle);
            if (r1am.dot(sumMuscle) > r1bm.dot(sumMuscle))
                r1 = r1a, other1 = r1b;
            else
                r1 = r1b, other1 = r1a;
            if (r2am.dot(sumMuscle) > r2bm.dot(sumMuscle))
                r2 = r2a, other2 = r2b;
            else
                r2 = r2b, other2 = r2a;
            // Flip to the active side if the path bulges the other way.
            normalizeOrZero((r1 - p1) + (r2 - p2), sumMuscle);
            if (sumMuscle.dot(wrapAxis) < 0.0) {
                r1 = other1;
                r2 = other2;
            }
            const V3 sumR = r1 + r2;
            if (sumR.dot((r1 - p1) + (r2 - p2)) < 0.0) farSide = true;
        }
    }

    V3 r1n, r2n;
    normalizeOrZero(r1, r1n);
    normalizeOrZero(r2, r2n);
    double angle = std::acos(r1n.dot(r2n));
    if (farSide) angle = -(2.0 * kPi - angle);  // OpenSim's sign: a negative arc length
    out.status = status;
    out.r1 = r1;
    out.r2 = r2;
    out.arcLength = radius * angle;
    return out;
}

}  // namespace neuromech
