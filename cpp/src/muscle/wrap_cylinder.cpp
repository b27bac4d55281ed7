#include "neuromech/muscle/wrap_cylinder.hpp"

#include <cmath>
#include <limits>

namespace neuromech {

namespace {

using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEps = std::numeric_limits<double>::epsilon();
// OpenSim WrapCylinder: at most 100 tangency refinements, to within 0.1 degree.
constexpr int kMaxRefinements = 100;
constexpr double kTangency = 0.1 * kPi / 180.0;
// Helix points are spaced about 2 mm apart (the spacing decides where tangency is checked).
constexpr double kSpacing = 0.002;
// The axis: through (0, 0, -1) along +z (OpenSim's p0, dn).
const V3 kAxisPoint(0.0, 0.0, -1.0);
const V3 kAxis(0.0, 0.0, 1.0);

int sign(double a) { return a >= 0.0 ? 1 : -1; }

// Unit vector of v, or zero below machine epsilon; returns |v| (OpenSim WrapMath::NormalizeOrZero).
double normalizeOrZero(const V3& v, V3& out) {
    const double n = v.norm();
    if (n >= kEps)
        out = v * (1.0 / n);
    else
        out.setZero();
    return n;
}

// Point of the line (linePoint, direction) closest to p.
V3 closestOnLine(const V3& p, const V3& linePoint, const V3& direction) {
    V3 v1, v2;
    const double mag = normalizeOrZero(p - linePoint, v1);
    normalizeOrZero(direction, v2);
    return linePoint + (v1.dot(v2) * mag) * v2;
}

double distanceSquaredToLine(const V3& p, const V3& linePoint, const V3& direction) {
    const V3 d = linePoint - p;
    const V3 n = direction.normalized();
    return (d - d.dot(n) * n).squaredNorm();
}

// Closest points of the lines p1p2 and p3p4: on the first at p1 + s (p2 - p1), on the second at
// p3 + t (p4 - p3). Parallel lines: s = t = NaN and the points NaN.
void closestPointsOfLines(const V3& p1, const V3& p2, const V3& p3, const V3& p4, V3& on12,
                          double& s, V3& on34, double& t) {
    V3 u1, u2;
    const double mag1 = normalizeOrZero(p2 - p1, u1);
    const double mag2 = normalizeOrZero(p4 - p3, u2);
    const V3 c = u1.cross(u2);
    const double denom = c.squaredNorm();
    if (std::abs(denom) <= 2e-13) {  // SIMM's ROUNDOFF_ERROR
        s = t = kNaN;
        on12 = on34 = V3::Constant(kNaN);
        return;
    }
    Eigen::Matrix3d m;
    m.row(0) = (p3 - p1).transpose();
    m.row(1) = u1.transpose();
    m.row(2) = c.transpose();
    t = m.determinant() / denom;
    on34 = p3 + t * u2;
    m.row(1) = u2.transpose();
    s = m.determinant() / denom;
    on12 = p1 + s * u1;
    s /= mag1;
    t /= mag2;
}

// Intersection of the segment a-b with the plane n.x + d = 0 (within 1e-5 of the segment).
bool segmentPlane(const V3& a, const V3& b, const V3& n, double d, V3& out) {
    const V3 v = b - a;
    const double dot = v.dot(n);
    if (std::abs(dot) < 1e-5) return false;
    const double t = (-d - n.dot(a)) / dot;
    if (t < -1e-5 || t > 1.0 + 1e-5) return false;
    out = a + t * v;
    return true;
}

// Slides tangent point r along the axis when the line p -> r and the helix's first step r -> w
// differ in their angle with the axis by more than kTangency; returns whether it moved.
bool adjustTangentPoint(const V3& p, V3& r, const V3& w) {
    V3 pr, rw;
    normalizeOrZero(r - p, pr);
    normalizeOrZero(w - r, rw);
    const double alpha = std::acos(pr.dot(kAxis)), omega = std::acos(rw.dot(kAxis));
    if (!(std::abs(alpha - omega) > kTangency)) return false;
    const V3 pa = closestOnLine(p, r, kAxis), wa = closestOnLine(w, r, kAxis);
    V3 onPW, onAxis;
    double s, t;
    closestPointsOfLines(p, w, pa, wa, onPW, s, onAxis, t);
    r += 1.5 * (onAxis - r);
    return true;
}

// Point of the helix from r1 (angle 0) to r2 at fraction t: r1 turned about the axis by
// sense * t * theta and moved t * axial along it.
V3 helixPoint(const V3& r1, double sense, double theta, double axial, double t) {
    const double a = sense * t * theta, c = std::cos(a), s = std::sin(a);
    return V3(c * r1.x() - s * r1.y(), s * r1.x() + c * r1.y(), r1.z()) + kAxis * (t * axial);
}

// The helix from r1 to r2 on a cylinder of `radius` and its length; with refineTangency, first
// slides r1 and r2 until the straight parts are tangent to it. OpenSim checks tangency at the
// second point of a 2 mm sampling of the helix (WrapCylinder::_make_spiral_path).
double helix(double radius, const V3& p1, const V3& p2, bool farSide, bool refineTangency, V3& r1,
             V3& r2) {
    const double sense = farSide ? -1.0 : 1.0;
    for (int iterations = 0;;) {
        const V3 a1 = closestOnLine(r1, kAxisPoint, kAxis),
                 a2 = closestOnLine(r2, kAxisPoint, kAxis);
        const double axial = (a2 - a1).dot(kAxis);
        const V3 u = r1 - a1, v = r2 - a2;
        double theta = std::atan2(u.cross(v).dot(kAxis), u.dot(v));
        if (farSide) theta = 2.0 * kPi - theta;
        const double x = radius * theta, y = axial;
        const double len = std::sqrt(x * x + y * y);
        const int n = std::max(1, static_cast<int>(len / kSpacing));
        if (!refineTangency || n < 2 || iterations >= kMaxRefinements) return len;
        const double t = 1.0 / n;
        const V3 w1 = helixPoint(r1, sense, theta, axial, t);
        const bool moved1 = adjustTangentPoint(p1, r1, w1);
        // OpenSim turns the already-moved r1 for the point next to r2.
        const V3 w2 = helixPoint(r1, sense, theta, axial, 1.0 - t);
        const bool moved2 = adjustTangentPoint(p2, r2, w2);
        if (!moved1 && !moved2) return len;
        ++iterations;
    }
}

// Candidate tangent points of the line from p (off the axis) to the circle of its axial
// cross-section: a and b, either side. Returns |p - axis point| and the axis point.
double tangentCandidates(double radius, const V3& p, V3& onAxis, V3& a, V3& b) {
    onAxis = closestOnLine(p, kAxisPoint, kAxis);
    V3 v;
    const double dist = normalizeOrZero(p - onAxis, v);
    const double sinTheta = radius / dist;
    double d = radius * sinTheta;
    const V3 foot = onAxis + d * v;
    d = std::sqrt(radius * radius - d * d);
    const V3 u = kAxis.cross(v);
    a = foot + d * u;
    b = foot - d * u;
    return dist;
}

}  // namespace

SegmentWrap wrapCylinder(double radius, double length, WrapSide side, const Eigen::Vector3d& p1,
                         const Eigen::Vector3d& p2, bool refineTangency) {
    SegmentWrap out;
    const double r2sq = radius * radius;
    const bool constrained = side.sign != 0;
    const int ax = side.axis, sg = side.sign;
    WrapStatus status = WrapStatus::Wrapped;
    bool farSide = false, longWrap = false;

    if (distanceSquaredToLine(p1, kAxisPoint, kAxis) < r2sq ||
        distanceSquaredToLine(p2, kAxisPoint, kAxis) < r2sq) {
        out.status = WrapStatus::InsideRadius;
        return out;
    }
    // Closest approach of the segment to the cylinder's axis segment.
    V3 near12, near00;
    double t12, t00;
    closestPointsOfLines(p1, p2, V3(0, 0, -0.5 * length), V3(0, 0, 0.5 * length), near12, t12,
                         near00, t00);
    const bool crosses = (near12 - near00).squaredNorm() < r2sq && t12 > 0.0 && t12 < 1.0;
    if (!constrained) {
        if (!crosses) return out;  // NoWrap
        status = WrapStatus::MandatoryWrap;
    }

    V3 p11, p22, r1a, r1b, r2a, r2b;
    const double p11dist = tangentCandidates(radius, p1, p11, r1a, r1b);
    const double p22dist = tangentCandidates(radius, p2, p22, r2a, r2b);
    V3 r1, r2;
    if (constrained) {
        if (sign(p1[ax]) == sg || sign(p2[ax]) == sg) {
            // An end point on the active side: the segment must cross the cylinder, or leave the
            // active side with its closest approach on the other side.
            if (crosses)
                status = WrapStatus::MandatoryWrap;
            else if (sign(p1[ax]) != sign(p2[ax]) && sign(near12[ax]) != sg)
                status = WrapStatus::Wrapped;
            else
                return out;  // NoWrap
        }
        const V3 r1am = r1a - p11, r1bm = r1b - p11, r2am = r2a - p22, r2bm = r2b - p22;
        const double alpha = std::acos(r1am.dot(r2bm) / (r1am.norm() * r2bm.norm()));
        const double beta = std::acos(r1bm.dot(r2am) / (r1bm.norm() * r2am.norm()));
        // Choose the pair on the active side; "a with b" (alpha) or "b with a" (beta).
        auto pairAB = [&](bool farIfAlphaGreater) {
            r1 = r1a;
            r2 = r2b;
            farSide = farIfAlphaGreater ? alpha > beta : !(alpha > beta);
        };
        auto pairBA = [&](bool farIfAlphaGreater) {
            r1 = r1b;
            r2 = r2a;
            farSide = farIfAlphaGreater ? alpha > beta : !(alpha > beta);
        };
        const bool aOn = sign(r1a[ax]) == sg, bOn = sign(r1b[ax]) == sg;
        if (aOn && bOn) {
            if (sign(r2a[ax]) == sg)
                pairBA(false);
            else
                pairAB(true);
        } else if (aOn && !bOn) {
            pairAB(true);
        } else if (!aOn && bOn) {
            pairBA(false);
        } else {
            if (sign(r2a[ax]) == sg) {
                pairBA(false);
            } else if (sign(r2b[ax]) == sg) {
                pairAB(true);
            } else {  // no candidate on the active side
                if (alpha > beta) {
                    r1 = r1a;
                    r2 = r2b;
                } else {
                    r1 = r1b;
                    r2 = r2a;
                }
                farSide = true;
            }
        }
        // A long wrap goes more than half way round.
        const V3 sumMuscle = (r1 - p1) + (r2 - p2), sumRadial = (r1 - p11) + (r2 - p22);
        if (sumRadial.dot(sumMuscle) < 0.0) longWrap = true;
    } else {
        // Unconstrained: the pair whose radial directions are closest.
        V3 u1a, u1b, u2a, u2b;
        normalizeOrZero(r1a - p11, u1a);
        normalizeOrZero(r1b - p11, u1b);
        normalizeOrZero(r2a - p22, u2a);
        normalizeOrZero(r2b - p22, u2b);
        const double d1 = u1a.dot(u2a), d2 = u1a.dot(u2b), d3 = u1b.dot(u2a), d4 = u1b.dot(u2b);
        if (d1 > d2 && d1 > d3 && d1 > d4) {
            r1 = r1a;
            r2 = r2a;
        } else if (d2 > d3 && d2 > d4) {
            r1 = r1a;
            r2 = r2b;
        } else if (d3 > d4) {
            r1 = r1b;
            r2 = r2a;
        } else {
            r1 = r1b;
            r2 = r2b;
        }
    }

    // The apex of the wrap: on the surface, above the axis point nearest the point of the segment
    // that divides it as the end points' distances from the axis do.
    const double t = p11dist / (p11dist + p22dist);
    const V3 mpt = p1 + t * (p2 - p1);
    const V3 axisPoint = closestOnLine(mpt, kAxisPoint, kAxis);
    V3 l1, l2, normal, vert1, vert2;
    normalizeOrZero(p1 - axisPoint, l1);
    normalizeOrZero(p2 - axisPoint, l2);
    normal = l1.cross(l2).normalized();
    normalizeOrZero(kAxis.cross(normal), vert1);
    normalizeOrZero(normal.cross(kAxis), vert2);
    const V3 apex1 = axisPoint + radius * vert1, apex2 = axisPoint + radius * vert2;
    const bool firstCloser = (mpt - apex1).squaredNorm() < (mpt - apex2).squaredNorm();
    const V3 apex = (firstCloser != farSide) ? apex1 : apex2;

    // Slide r1 and r2 along the axis onto the plane through p1, p2 and the apex.
    V3 u, v;
    normalizeOrZero(p1 - apex, u);
    normalizeOrZero(p2 - apex, v);
    normal = u.cross(v).normalized();
    const double d = -p1.dot(normal);
    V3 r1p, r2p;
    const bool r1Inter = segmentPlane(r1 - 10.0 * kAxis, r1 + 10.0 * kAxis, normal, d, r1p);
    const bool r2Inter = segmentPlane(r2 - 10.0 * kAxis, r2 + 10.0 * kAxis, normal, d, r2p);
    // OpenSim measures these along the line through p11 with direction p22 (as a vector).
    if (r1Inter) {
        const V3 c = closestOnLine(r1p, p11, p22);
        if ((c - p22).squaredNorm() < (p11 - p22).squaredNorm()) r1 = r1p;
    }
    if (r2Inter) {
        const V3 c = closestOnLine(r2p, p11, p22);
        if ((c - p11).squaredNorm() < (p22 - p11).squaredNorm()) r2 = r2p;
    }

    // Both tangent points beyond the cylinder's ends: no wrap.
    const double halfL = 0.5 * length;
    if ((r1.z() < -halfL || r1.z() > halfL) && (r2.z() < -halfL || r2.z() > halfL)) return out;

    out.arcLength = helix(radius, p1, p2, longWrap, refineTangency, r1, r2);
    out.r1 = r1;
    out.r2 = r2;
    out.status = status;
    return out;
}

}  // namespace neuromech
