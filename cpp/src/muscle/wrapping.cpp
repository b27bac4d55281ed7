#include "neuromech/muscle/wrapping.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/frame_math.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/muscle/wrap_cylinder.hpp"
#include "neuromech/muscle/wrap_ellipsoid.hpp"
#include "neuromech/muscle/wrap_sphere.hpp"

namespace neuromech {

WrapSide parseWrapQuadrant(const std::string& q, const std::string& where) {
    if (q == "all" || q == "ALL" || q == "All" || q == "Unassigned" || q.empty()) return {0, 0};
    const char* axes = "xyz";
    for (int a = 0; a < 3; ++a) {
        const std::string lo(1, axes[a]), up(1, static_cast<char>(axes[a] - 'a' + 'A'));
        if (q == lo || q == "+" + lo || q == up || q == "+" + up) return {a, 1};
        if (q == "-" + lo || q == "-" + up) return {a, -1};
    }
    fail(where, ": quadrant '", q, "' is not one of all, +x, -x, +y, -y, +z, -z");
}

WrapMethod parseWrapMethod(const std::string& m, const std::string& where) {
    if (m == "hybrid" || m == "Hybrid" || m == "HYBRID" || m == "Unassigned" || m.empty())
        return WrapMethod::Hybrid;
    if (m == "midpoint" || m == "Midpoint" || m == "MIDPOINT") return WrapMethod::Midpoint;
    if (m == "axial" || m == "Axial" || m == "AXIAL") return WrapMethod::Axial;
    fail(where, ": wrapping method '", m, "' is not one of hybrid, midpoint, axial");
}

WrapSurface resolveWrapSurface(const Model& model, const WrapObjectSpec& spec,
                               const std::string& who) {
    const char* types[] = {"WrapCylinder", "WrapSphere", "WrapEllipsoid", "WrapTorus"};
    const std::string at = message(who, " wraps over ", types[static_cast<int>(spec.shape)], " '",
                                   spec.name, "' on body '", spec.body, "'");
    WrapSurface s;
    s.name = spec.name;
    s.shape = spec.shape;
    s.body = -1;
    for (int b = 0; b < model.numBodies(); ++b)
        if (model.bodyNames()[b] == spec.body) s.body = b;
    if (s.body < 0) fail(at, ", which is not in model '", model.name(), "'");
    if (spec.shape == WrapObjectSpec::Shape::Torus)
        fail(at,
             ": WrapTorus is not supported (supported: WrapCylinder, WrapSphere, WrapEllipsoid)");
    if (!spec.translation.allFinite() || !spec.xyzBodyRotation.allFinite())
        fail(at, ": translation or xyz_body_rotation is not finite");
    s.bodyFromWrap = Eigen::Isometry3d::Identity();
    s.bodyFromWrap.linear() = rotationBodyFixedXYZ(spec.xyzBodyRotation);
    s.bodyFromWrap.translation() = spec.translation;
    s.radius = spec.radius;
    s.length = spec.length;
    s.dimensions = spec.dimensions;
    if (spec.shape != WrapObjectSpec::Shape::Ellipsoid &&
        !(s.radius >= 0.0 && std::isfinite(s.radius)))
        fail(at, ": radius ", s.radius, " should be >= 0");
    if (spec.shape == WrapObjectSpec::Shape::Cylinder &&
        !(s.length >= 0.0 && std::isfinite(s.length)))
        fail(at, ": length ", s.length, " should be >= 0");
    if (spec.shape == WrapObjectSpec::Shape::Ellipsoid &&
        !(s.dimensions.minCoeff() > 0.0 && s.dimensions.allFinite()))
        fail(at, ": dimensions (", s.dimensions.transpose(), ") should all be > 0");
    s.side = parseWrapQuadrant(spec.quadrant, at);
    s.active = spec.active;
    return s;
}

SegmentWrap wrapSegment(const WrapSurface& s, WrapMethod method, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& p2, bool singleWrap) {
    switch (s.shape) {
        case WrapObjectSpec::Shape::Cylinder:
            return wrapCylinder(s.radius, s.length, s.side, p1, p2, !singleWrap);
        case WrapObjectSpec::Shape::Sphere:
            return wrapSphere(s.radius, s.side, p1, p2);
        case WrapObjectSpec::Shape::Ellipsoid:
            return wrapEllipsoid(s.dimensions, s.side, method, p1, p2);
        default:
            fail("wrap object '", s.name, "': WrapTorus is not supported");
    }
}

double wrappedPathLength(const std::vector<WrappedPathPoint>& path) {
    double length = 0.0;
    for (size_t i = 1; i < path.size(); ++i)
        length += onSurface(path[i - 1], path[i]) ? path[i].arcLength
                                                  : (path[i].ground - path[i - 1].ground).norm();
    return length;
}

namespace {

// n values of T: on the stack up to N (a path crosses a few wrap objects), on the heap beyond;
// keeps the per-call wrapping of a path allocation-free.
template <class T, std::size_t N>
class SmallArray {
  public:
    SmallArray(std::size_t n, const T& value) : n_(n) {
        if (n > N)
            heap_.assign(n, value);
        else
            std::fill_n(local_.begin(), n, value);
    }
    T& operator[](std::size_t i) { return n_ > N ? heap_[i] : local_[i]; }

  private:
    std::size_t n_;
    std::array<T, N> local_;
    std::vector<T> heap_;
};

// OpenSim GeometryPath::applyWrapObjects on `path`; `measure(point)` is OpenSim's
// getLocationInGround, which caches a tangent point's first measured location.
template <class Measure>
void iterateWraps(const Model& model, const Data& data, const std::vector<WrapSurface>& surfaces,
                  const std::vector<PathWrapUse>& wraps, const std::vector<char>& active,
                  std::vector<WrappedPathPoint>& path, Measure&& measure) {
    const int nw = static_cast<int>(wraps.size());
    const int np = static_cast<int>(active.size());
    // Ground placement (X_GW) at this pose of each wrap's surface.
    SmallArray<Eigen::Isometry3d, 8> groundFromWrap(nw, Eigen::Isometry3d::Identity());
    SmallArray<char, 8> placed(nw, 0);
    auto placement = [&](int w) -> const Eigen::Isometry3d& {
        if (!placed[w]) {
            const WrapSurface& surf = surfaces[wraps[w].surface];
            groundFromWrap[w] = calcBodyTransform(model, data, surf.body) * surf.bodyFromWrap;
            placed[w] = 1;
        }
        return groundFromWrap[w];
    };
    auto removeTangentPoints = [&](int w) {
        for (size_t j = 0; j < path.size(); ++j)
            if (path[j].wrap == w) {
                path.erase(path.begin() + j, path.begin() + j + 2);
                return;
            }
    };
    auto length = [&]() {
        double l = 0.0;
        Eigen::Vector3d prev = measure(path[0]);
        for (size_t i = 1; i < path.size(); ++i) {
            const Eigen::Vector3d g = measure(path[i]);
            l += onSurface(path[i - 1], path[i]) ? path[i].arcLength : (g - prev).norm();
            prev = g;
        }
        return l;
    };

    SmallArray<int, 8> order(nw, 0), result(nw, 0);
    for (int i = 0; i < nw; ++i) order[i] = i;
    const int maxIterations = nw < 2 ? 1 : 8;
    double lastLength = std::numeric_limits<double>::infinity();
    for (int kk = 0; kk < maxIterations; ++kk) {
        for (int i = 0; i < nw; ++i) {
            result[i] = static_cast<int>(WrapStatus::NoWrap);
            const int w = order[i];
            const PathWrapUse& use = wraps[w];
            const WrapSurface& surf = surfaces[use.surface];
            removeTangentPoints(w);
            if (!surf.active) continue;
            // The first and last active points of the wrap's range, then their places in the path.
            const int wrapStart = use.rangeBegin < 1 ? 0 : use.rangeBegin - 1;
            const int wrapEnd = use.rangeEnd < 1 ? np - 1 : use.rangeEnd - 1;
            int jfwd = wrapStart;
            while (jfwd <= wrapEnd && !active[jfwd]) ++jfwd;
            if (jfwd > wrapEnd) return;  // OpenSim stops wrapping the path altogether
            int jrev = wrapEnd;
            while (jrev >= wrapStart && !active[jrev]) --jrev;
            int start = -1, end = -1;
            for (size_t j = 0; j < path.size(); ++j) {
                if (path[j].pathPoint == jfwd) start = static_cast<int>(j);
                if (path[j].pathPoint == jrev) end = static_cast<int>(j);
            }
            if (start < 0 || end < 0) return;
            // The segment to wrap: the first that must wrap, else the least lengthening.
            const Eigen::Isometry3d& X_GW = placement(w);
            const Eigen::Isometry3d X_WG = X_GW.inverse();
            SegmentWrap best;
            int bestEnd = -1;
            double minChange = std::numeric_limits<double>::infinity();
            for (int pt1 = start; pt1 < end; ++pt1) {
                const int pt2 = pt1 + 1;
                if (onSurface(path[pt1], path[pt2])) continue;
                const SegmentWrap wr = wrapSegment(surf, use.method, X_WG * path[pt1].position,
                                                   X_WG * path[pt2].position, nw == 1);
                result[i] = static_cast<int>(wr.status);
                if (wr.status == WrapStatus::MandatoryWrap) {
                    best = wr;
                    bestEnd = pt2;
                    break;
                }
                if (wr.status == WrapStatus::Wrapped) {
                    // OpenSim GeometryPath::calcPathLengthChange.
                    const Eigen::Vector3d g1 = measure(path[pt1]), g2 = measure(path[pt2]);
                    const double change = (g1 - X_GW * wr.r1).norm() + wr.arcLength +
                                          (g2 - X_GW * wr.r2).norm() - (g1 - g2).norm();
                    if (change < minChange) {
                        best = wr;
                        bestEnd = pt2;
                        minChange = change;
                    }
                }
            }
            if (bestEnd < 0) continue;
            // Insert r1 and r2 as points fixed on the surface's body.
            WrappedPathPoint t1, t2;
            t1.body = t2.body = surf.body;
            t1.local = surf.bodyFromWrap * best.r1;
            t2.local = surf.bodyFromWrap * best.r2;
            t1.position = X_GW * best.r1;
            t2.position = X_GW * best.r2;
            t1.wrap = t2.wrap = w;
            t1.surface = t2.surface = use.surface;
            t2.second = true;
            t2.arcLength = best.arcLength;
            path.insert(path.begin() + bestEnd, {t1, t2});
        }
        const double l = length();
        if (std::abs(l - lastLength) < 0.0005) break;
        lastLength = l;
        // If the first wrap did not wrap and the second found a point inside its surface, swap
        // them and start again without the first's tangent points.
        if (kk == 0 && nw > 1 && result[0] == static_cast<int>(WrapStatus::NoWrap) &&
            result[1] == static_cast<int>(WrapStatus::InsideRadius)) {
            order[0] = 1;
            order[1] = 0;
            removeTangentPoints(0);
        }
    }
}

}  // namespace

void applyPathWraps(const Model& model, const Data& data, const std::vector<WrapSurface>& surfaces,
                    const std::vector<PathWrapUse>& wraps, const std::vector<char>& active,
                    std::vector<WrappedPathPoint>& path) {
    // The first measured ground location of each wrap's two tangent points (OpenSim's per-state
    // cache of Point::getLocationInGround, which a moved PathWrapPoint does not refresh).
    SmallArray<Eigen::Vector3d, 16> measured(2 * wraps.size(), Eigen::Vector3d::Zero());
    SmallArray<char, 16> isMeasured(2 * wraps.size(), 0);
    auto measure = [&](const WrappedPathPoint& p) -> Eigen::Vector3d {
        if (p.wrap < 0) return p.position;
        const size_t k = 2 * p.wrap + (p.second ? 1 : 0);
        if (!isMeasured[k]) {
            measured[k] = p.position;
            isMeasured[k] = 1;
        }
        return measured[k];
    };
    if (!wraps.empty() && !path.empty())
        iterateWraps(model, data, surfaces, wraps, active, path, measure);
    for (WrappedPathPoint& p : path) p.ground = measure(p);
}

}  // namespace neuromech
