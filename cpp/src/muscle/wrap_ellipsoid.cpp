#include "neuromech/muscle/wrap_ellipsoid.hpp"

#include <SimTKcommon.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace neuromech {

namespace {

using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRoundoff = 2e-13;  // SIMM's ROUNDOFF_ERROR
// OpenSim WrapEllipsoid's constants.
constexpr double kTiny = 1e-8;          // tangent-point iteration: squared residual
constexpr double kMuBlendMin = 0.7073;  // at or below: the fan alone (must exceed cos 45 deg)
constexpr double kMuBlendMax = 0.9;     // at or above: the axial (Frans) point alone
constexpr int kFanSamples = 300;
constexpr double kSvBoundaryBlend = 0.3;
constexpr double kSegment = 0.001;  // surface path chords of about 1 mm
constexpr int kMaxSegments = 499;

int sign(double a) { return a >= 0.0 ? 1 : -1; }
double sqr(double x) { return x * x; }

double normalizeOrZero(const V3& v, V3& out) {
    const double n = v.norm();
    if (n >= kEps)
        out = v * (1.0 / n);
    else
        out.setZero();
    return n;
}

// Closest point (x, y) of the ellipse (x/a)^2 + (y/b)^2 = 1 to (u, v) (Eberly, Graphics Gems IV).
void closestOnEllipse(double a, double b, double u, double v, double& x, double& y) {
    const double a2 = a * a, b2 = b * b, a2u2 = a2 * u * u, b2v2 = b2 * v * v;
    const bool nearX = std::abs(u) <= kRoundoff, nearY = std::abs(v) <= kRoundoff;
    if (nearX && nearY) {
        if (a < b) {
            x = u < 0.0 ? -a : a;
            y = v;
        } else {
            x = u;
            y = v < 0.0 ? -b : b;
        }
        return;
    }
    if (nearX) {
        if (a >= b || std::abs(v) >= b - a2 / b) {
            x = u;
            y = v >= 0 ? b : -b;
        } else {
            y = b2 * v / (b2 - a2);
            const double ydb = y / b;
            x = a * std::sqrt(std::abs(1 - ydb * ydb));
        }
        return;
    }
    if (nearY) {
        if (b >= a || std::abs(u) >= a - b2 / a) {
            x = u >= 0 ? a : -a;
            y = v;
        } else {
            x = a2 * u / (a2 - b2);
            const double xda = x / a;
            y = b * std::sqrt(std::abs(1 - xda * xda));
        }
        return;
    }
    double t = (u / a) * (u / a) + (v / b) * (v / b) < 1.0
                   ? 0.0
                   : std::max(a, b) * std::sqrt(u * u + v * v);
    double P = 0, Q = 0;
    for (int i = 0; i < 64; ++i) {
        P = t + a2;
        Q = t + b2;
        const double f = P * P * Q * Q - a2u2 * Q * Q - b2v2 * P * P;
        if (std::abs(f) < 1e-9) break;
        const double fp = 2.0 * (P * Q * (P + Q) - a2u2 * Q - b2v2 * P);
        t -= f / fp;
    }
    x = a2 * u / P;
    y = b2 * v / Q;
}

// Closest point of the ellipsoid with semi-axes a to p (Eberly, Graphics Gems IV). Points within
// round-off of a coordinate plane (or any point, when `planeAxis` >= 0 names the plane normal to
// that axis) reduce to the ellipse in that plane; `dims` (the unscaled semi-axes) picks the
// narrowest section when several planes qualify. If the iteration fails, `out` is unchanged.
void closestOnEllipsoid(const V3& a, const V3& dims, const V3& p, V3& out, int planeAxis = -1) {
    if (planeAxis < 0) {
        double minSum = kInf;
        for (int i = 0; i < 3; ++i)
            if (std::abs(p[i]) <= kRoundoff) {
                double sum = 0;
                for (int j = 0; j < 3; ++j)
                    if (j != i) sum += dims[j];
                if (minSum > sum) {
                    planeAxis = i;
                    minSum = sum;
                }
            }
    }
    if (planeAxis == 0) {
        out.x() = p.x();
        closestOnEllipse(a.y(), a.z(), p.y(), p.z(), out.y(), out.z());
        return;
    }
    if (planeAxis == 1) {
        out.y() = p.y();
        closestOnEllipse(a.z(), a.x(), p.z(), p.x(), out.z(), out.x());
        return;
    }
    if (planeAxis == 2) {
        out.z() = p.z();
        closestOnEllipse(a.x(), a.y(), p.x(), p.y(), out.x(), out.y());
        return;
    }
    const double a2 = a.x() * a.x(), b2 = a.y() * a.y(), c2 = a.z() * a.z();
    const double u = p.x(), v = p.y(), w = p.z();
    const double a2u2 = a2 * u * u, b2v2 = b2 * v * v, c2w2 = c2 * w * w;
    double t =
        (u / a.x()) * (u / a.x()) + (v / a.y()) * (v / a.y()) + (w / a.z()) * (w / a.z()) < 1.0
            ? 0.0
            : a.maxCoeff() * std::sqrt(u * u + v * v + w * w);
    for (int i = 0; i < 64; ++i) {
        const double P = t + a2, Q = t + b2, R = t + c2;
        const double P2 = P * P, Q2 = Q * Q, R2 = R * R;
        const double f = P2 * Q2 * R2 - a2u2 * Q2 * R2 - b2v2 * P2 * R2 - c2w2 * P2 * Q2;
        if (std::abs(f) < 1e-09) {
            out = V3(a2 * u / P, b2 * v / Q, c2 * w / R);
            return;
        }
        const double PQ = P * Q, PR = P * R, QR = Q * R, PQR = P * Q * R;
        const double fp = 2.0 * (PQR * (QR + PR + PQ) - a2u2 * QR * (Q + R) - b2v2 * PR * (P + R) -
                                 c2w2 * PQ * (P + Q));
        t -= f / fp;
    }
}

// Residuals of the tangent-point conditions for r (and the plane offset d): on the wrapping plane
// (vs, vs4), on the ellipsoid, and p on the tangent plane at r.
double residual(const V3& r, double d, const V3& p, const V3& a, const V3& vs, double vs4,
                double ee[4]) {
    V3 nr;
    for (int i = 0; i < 3; ++i) nr[i] = 2.0 * r[i] / sqr(a[i]);
    ee[0] = vs.dot(r) + vs4;
    ee[1] = -1.0;
    for (int i = 0; i < 3; ++i) ee[1] += sqr(r[i] / a[i]);
    ee[2] = nr.dot(r) + d;
    ee[3] = nr.dot(p) + d;
    return sqr(ee[0]) + sqr(ee[1]) + sqr(ee[2]) + sqr(ee[3]);
}

// Moves r (starting on the surface) to the point of the wrapping plane's section where the line
// from p is tangent: OpenSim's damped Gauss-Newton iteration (WrapEllipsoid::calcTangentPoint),
// to a squared residual of 1e-8. All in the scaled frame; the center is the origin.
void tangentPoint(double pe, V3& r, const V3& p, const V3& a, const V3& vs, double vs4) {
    if (std::abs(pe) < 0.0001) {
        r = p;
        return;
    }
    V3 nr;
    for (int i = 0; i < 3; ++i) nr[i] = 2.0 * r[i] / sqr(a[i]);
    double d = -nr.dot(r);
    double ee[4];
    double ssq = residual(r, d, p, a, vs, vs4, ee), ssqo = ssq;
    double alpha = 0.01;
    V3 pm;
    normalizeOrZero(p, pm);
    for (int nit = 0; ssq > kTiny && nit < 50; ++nit) {
        SimTK::Mat44 J;
        for (int i = 0; i < 3; ++i) {
            J(i, 0) = vs[i];
            J(i, 1) = 2.0 * r[i] / sqr(a[i]);
            J(i, 2) = 2.0 * (2.0 * r[i]) / sqr(a[i]);
            J(i, 3) = 2.0 * p[i] / sqr(a[i]);
        }
        J(3, 0) = 0.0;
        J(3, 1) = 0.0;
        J(3, 2) = 1.0;
        J(3, 3) = 1.0;
        V3 pr;
        normalizeOrZero(p - r, pr);
        const double pcos = pr.dot(pm);
        const double dd = pcos > 0.1 ? 1.0 - std::pow(pcos, 100) : 1.0;
        double v[4], diag[4], vt[4] = {0, 0, 0, 0};
        for (int i = 0; i < 4; ++i) {
            v[i] = 0.0;
            for (int j = 0; j < 4; ++j) v[i] -= J(i, j) * ee[j];
        }
        SimTK::Mat44 JJ;
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                JJ(i, j) = 0.0;
                for (int k = 0; k < 4; ++k) JJ(i, j) += J(i, k) * J(j, k);
            }
        for (int i = 0; i < 4; ++i) diag[i] = JJ(i, i);
        // Increase the damping until a step does not raise the residual (steps are kept).
        for (int nit2 = 0; ssq >= ssqo && nit2 < 1000; ++nit2) {
            for (int i = 0; i < 4; ++i) JJ(i, i) = diag[i] * (1.0 + alpha);
            const SimTK::Mat44 inv = JJ.invert();
            for (int i = 0; i < 4; ++i) {
                vt[i] = 0.0;
                for (int j = 0; j < 4; ++j) vt[i] += dd * inv(i, j) * v[j] / 16.0;
            }
            for (int i = 0; i < 3; ++i) r[i] += vt[i];
            d += vt[3];
            ssqo = ssq;
            ssq = residual(r, d, p, a, vs, vs4, ee);
            alpha *= 4.0;
        }
        alpha /= 8.0;
        // Then double the step while the residual falls, and take back the last doubling.
        double fakt = 0.5;
        for (int nit2 = 0; ssq <= ssqo && nit2 < 1000; ++nit2) {
            fakt *= 2.0;
            for (int i = 0; i < 3; ++i) r[i] += vt[i] * fakt;
            d += vt[3] * fakt;
            ssqo = ssq;
            ssq = residual(r, d, p, a, vs, vs4, ee);
        }
        for (int i = 0; i < 3; ++i) r[i] -= vt[i] * fakt;
        d -= vt[3] * fakt;
        ssq = residual(r, d, p, a, vs, vs4, ee);
        ssqo = ssq;
    }
}

// The path on the surface from r1 to r2 along the section by the plane (vs, vs4): chords of about
// 1 mm (at most 499) between points swept about an axis point of the plane and projected onto the
// surface (OpenSim WrapEllipsoid::CalcDistanceOnEllipsoid). Returns the length (scaled frame) and
// the second and second-to-last points (w1, w2) when there are more than two; `factor` is the
// frame's scale.
double surfacePath(const V3& r1, const V3& r2, const V3& a, const V3& vs, double vs4, bool farSide,
                   double factor, int& numPoints, V3& w1, V3& w2) {
    const double len = (r1 - r2).norm() / factor;
    if (len < kSegment) {
        numPoints = 2;
        return len * factor;
    }
    const int n = std::min(kMaxSegments, static_cast<int>(len / kSegment));
    numPoints = n + 1;
    int imax = 0;
    for (int i = 1; i < 3; ++i)
        if (std::abs(vs[i]) > std::abs(vs[imax])) imax = i;
    const V3 u = V3::Unit(imax);
    const double mu = (-vs4) / vs.dot(u);
    const V3 a0 = mu * u;
    V3 ar1, ar2, vsz;
    normalizeOrZero(r1 - a0, ar1);
    normalizeOrZero(r2 - a0, ar2);
    const double phi0 = std::acos(ar1.dot(ar2));
    const double dphi = farSide ? -(2 * kPi - phi0) / n : phi0 / n;
    normalizeOrZero(ar1.cross(ar2), vsz);
    const V3 vsy = vsz.cross(ar1);
    V3 f2;
    for (int j = 0; j < 3; ++j) f2[j] = a0[j] / a[j];
    const double cc = f2.dot(f2) - 1.0;
    double length = 0.0;
    V3 prev = r1;
    for (int i = 0; i < n - 1; ++i) {
        const double phi = (i + 1) * dphi;
        const V3 r = ar1 * std::cos(phi) + vsy * std::sin(phi);
        V3 f1;
        for (int j = 0; j < 3; ++j) f1[j] = r[j] / a[j];
        const double aa = f1.dot(f1), bb = 2.0 * f1.dot(f2);
        const double mu3 = (-bb + std::sqrt(sqr(bb) - 4.0 * aa * cc)) / (2.0 * aa);
        const V3 s = a0 + mu3 * r;
        if (i == 0) w1 = s;
        w2 = s;
        length += (s - prev).norm();
        prev = s;
    }
    length += (r2 - prev).norm();
    return length;
}

}  // namespace

SegmentWrap wrapEllipsoid(const Eigen::Vector3d& dimensions, WrapSide side, WrapMethod method,
                          const Eigen::Vector3d& point1, const Eigen::Vector3d& point2) {
    SegmentWrap out;
    const int ax = side.axis, sg = side.sign;
    // Work in a frame scaled so that the semi-axes are about 1.
    const double factor = 3.0 / dimensions.sum();
    const V3 p1 = point1 * factor, p2 = point2 * factor, a = dimensions * factor;
    double p1e = -1.0, p2e = -1.0;
    for (int i = 0; i < 3; ++i) {
        p1e += sqr(p1[i] / a[i]);
        p2e += sqr(p2[i] / a[i]);
    }
    if (p1e < -0.0001 || p2e < -0.0001) {
        out.status = WrapStatus::InsideRadius;
        return out;
    }
    const V3 p1p2 = p1 - p2;
    V3 p1m, p2m;
    normalizeOrZero(p1, p1m);
    normalizeOrZero(p2, p2m);
    if (std::abs(p1m.dot(p2m) - 1.0) < 0.0001) return out;  // end points in line with the center

    // Crossings of the line p2 + l (p1 - p2) with the ellipsoid, both inside (0, 1).
    V3 f1, f2;
    for (int i = 0; i < 3; ++i) {
        f1[i] = p1p2[i] / a[i];
        f2[i] = p2[i] / a[i];
    }
    const double aa = f1.dot(f1), bb = 2.0 * f1.dot(f2), cc = f2.dot(f2) - 1.0;
    const double disc = sqr(bb) - 4.0 * aa * cc;
    if (disc < 0.0) return out;
    const double l1 = (-bb + std::sqrt(disc)) / (2.0 * aa),
                 l2 = (-bb - std::sqrt(disc)) / (2.0 * aa);
    if (!(0.0 < l1 && l1 < 1.0) || !(0.0 < l2 && l2 < 1.0)) return out;
    V3 r1 = p2 + l1 * p1p2, r2 = p2 + l2 * p1p2;

    // ==== The wrapping plane: a surface point c1 near the segment.
    const V3 r1r2 = r2 - r1;
    // (1) Axial ("Frans"): for each axis, sv where the chord crosses the plane normal to it and
    // c1 in that plane's section; the axis most parallel to the segment is used.
    V3 mu;
    normalizeOrZero(p1p2, mu);
    double t[3];
    V3 tsv[3], tc1[3];
    for (int i = 0; i < 3; ++i) {
        mu[i] = std::abs(mu[i]);
        t[i] = (0.0 - r1[i]) / r1r2[i];
        tsv[i] = r1 + t[i] * r1r2;
        tc1[i].setZero();
        closestOnEllipsoid(a, dimensions, tsv[i], tc1[i], i);
    }
    int best = 0;
    for (int i = 1; i < 3; ++i)
        if (mu[i] > mu[best]) best = i;
    double muBest = mu[best];
    V3 c1 = V3::Zero();
    double fanWeight = -kInf;
    if (method == WrapMethod::Hybrid || method == WrapMethod::Axial) {
        if (method == WrapMethod::Hybrid && muBest > kMuBlendMin) {
            // Fade the axial point out when its sv nears the ends of the chord.
            double s = 1.0;
            if (t[best] < 0.0 || t[best] > 1.0)
                s = 0.0;
            else if (t[best] < kSvBoundaryBlend)
                s = t[best] / kSvBoundaryBlend;
            else if (t[best] > (1.0 - kSvBoundaryBlend))
                s = (1.0 - t[best]) / kSvBoundaryBlend;
            if (s < 1.0) muBest = kMuBlendMin + s * (muBest - kMuBlendMin);
        }
        if (method == WrapMethod::Axial || muBest > kMuBlendMin) {
            c1 = tc1[best];
        }
        if (method == WrapMethod::Hybrid && muBest < kMuBlendMax) {
            // (2) Fan: the mean direction from the chord's points to their closest surface points.
            V3 vsum = V3::Zero();
            const V3 mid = r1 + 0.5 * r1r2;
            V3 c = tc1[0];  // (a failed closest point keeps the previous one, as in OpenSim)
            for (int i = 1; i < kFanSamples - 1; ++i) {
                const double tt = static_cast<double>(i) / kFanSamples;
                const V3 s = r1 + tt * r1r2;
                closestOnEllipsoid(a, dimensions, s, c);
                V3 v;
                normalizeOrZero(c - s, v);
                vsum += v;
            }
            normalizeOrZero(vsum, vsum);
            const V3 fanPoint = mid + vsum;
            if (muBest <= kMuBlendMin) {
                closestOnEllipsoid(a, dimensions, fanPoint, c1);
                fanWeight = 1.0;
            } else {
                const double tt = (muBest - kMuBlendMin) / (kMuBlendMax - kMuBlendMin);
                const double oneMinusT = 1.0 - tt;
                V3 fanC1 = tc1[1];
                closestOnEllipsoid(a, dimensions, fanPoint, fanC1);
                const V3 blend = tt * c1 + oneMinusT * fanC1;
                closestOnEllipsoid(a, dimensions, blend, c1);
                fanWeight = oneMinusT;
            }
        }
    } else {  // midpoint
        closestOnEllipsoid(a, dimensions, r1 + 0.5 * (r2 - r1), c1);
    }
    // Start the tangent points at c1 so that they stay on its side.
    bool useC1 = true;
    if (method == WrapMethod::Axial) useC1 = t[best] > 0.0 && t[best] < 1.0;
    if (useC1) r1 = r2 = c1;

    // A constrained side: move c1 to the active half (towards the section's edge by the fan's
    // weight).
    if (sg != 0 && sign(c1[ax]) != sg) {
        const V3 origC1 = c1;
        c1[ax] = -c1[ax];
        r1 = r2 = c1;
        // (OpenSim's guess of a weight for the axial-only case compares with -infinity within
        // round-off, which never holds: the weight stays -infinity there.)
        if (fanWeight > 1.0) fanWeight = 1.0;
        if (fanWeight > 0.0) {
            const double bisection = (origC1[ax] + c1[ax]) / 2.0;
            c1[ax] = c1[ax] + fanWeight * (bisection - c1[ax]);
            const V3 tc = c1;
            closestOnEllipsoid(a, dimensions, tc, c1);
        }
    }

    // The plane through p1, p2 and c1; the tangent points in it.
    V3 vs;
    normalizeOrZero(p1p2.cross(p1 - c1), vs);
    const double vs4 = -vs.dot(c1);
    tangentPoint(p1e, r1, p1, a, vs, vs4);
    tangentPoint(p2e, r2, p2, a, vs, vs4);

    bool farSide = false;
    int numPoints = 0;
    V3 w1 = V3::Zero(), w2 = V3::Zero();
    double length = surfacePath(r1, r2, a, vs, vs4, farSide, factor, numPoints, w1, w2);
    if (sg != 0 && numPoints > 2) {
        // A wrong-way wrap (the first or last chord turns back towards its end point): go round
        // the far side instead.
        V3 r1p1, r1w1, r2p2, r2w2;
        normalizeOrZero(p1 - r1, r1p1);
        normalizeOrZero(w1 - r1, r1w1);
        normalizeOrZero(p2 - r2, r2p2);
        normalizeOrZero(w2 - r2, r2w2);
        if (r1p1.dot(r1w1) > 0.0 || r2p2.dot(r2w2) > 0.0) {
            farSide = true;
            length = surfacePath(r1, r2, a, vs, vs4, farSide, factor, numPoints, w1, w2);
        }
    }
    out.status = WrapStatus::MandatoryWrap;
    out.arcLength = length / factor;
    out.r1 = r1 / factor;
    out.r2 = r2 / factor;
    return out;
}

}  // namespace neuromech
