#include "neuromech/muscle/geometry_path.hpp"

#include <Simbody.h>

#include <limits>
#include <pugixml.hpp>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/body_wrench_jacobian.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/frame_math.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/muscle/path_reader.hpp"

namespace neuromech {

namespace {

// Wrap objects of the model's spec whose type readWrapObjects leaves out: (name, XML tag).
std::vector<std::pair<std::string, std::string>> unsupportedWrapObjects(const ModelSpec& spec) {
    std::vector<std::pair<std::string, std::string>> out;
    for (const RawElementSpec& r : spec.wrapObjects) {
        if (r.type == "WrapCylinder" || r.type == "WrapSphere" || r.type == "WrapEllipsoid" ||
            r.type == "WrapTorus")
            continue;
        pugi::xml_document doc;
        if (!doc.load_buffer(r.xml.data(), r.xml.size())) continue;
        out.emplace_back(doc.document_element().attribute("name").value(), r.type);
    }
    return out;
}

}  // namespace

PathSet::PathSet(const Model& model, const std::vector<PathSpec>& paths,
                 const std::vector<std::string>& names)
    : names_(names) {
    build(model, paths, readWrapObjects(model.spec()), unsupportedWrapObjects(model.spec()));
}

PathSet::PathSet(const Model& model, const std::vector<PathSpec>& paths,
                 const std::vector<std::string>& names,
                 const std::vector<WrapObjectSpec>& wrapObjects)
    : names_(names) {
    build(model, paths, wrapObjects, {});
}

void PathSet::build(const Model& model, const std::vector<PathSpec>& paths,
                    const std::vector<WrapObjectSpec>& wrapObjects,
                    const std::vector<std::pair<std::string, std::string>>& unsupported) {
    if (names_.size() != paths.size())
        fail("PathSet: ", paths.size(), " paths but ", names_.size(), " names");
    wrench_.assign(static_cast<size_t>(model.numBodies()), Vector6d::Zero());
    wrenchUsed_.assign(static_cast<size_t>(model.numBodies()), 0);
    loaded_.reserve(static_cast<size_t>(model.numBodies()));
    auto coordinate = [&](const std::string& c, const std::string& at) {
        for (int i = 0; i < model.nq(); ++i)
            if (model.coordinateNames()[i] == c) return i;
        fail(at, " refers to coordinate '", c, "', which is not in model '", model.name(), "'");
    };
    std::vector<int> surfaceOf(wrapObjects.size(), -1);  // wrap object -> index in surfaces_
    for (size_t k = 0; k < paths.size(); ++k) {
        const PathSpec& ps = paths[k];
        const std::string who = "muscle '" + names_[k] + "'";
        if (ps.points.size() < 2)
            fail(who, " has ", ps.points.size(), " path point(s); a path needs at least 2");
        Path p;
        for (const PathPointSpec& s : ps.points) {
            const std::string at = who + " path point '" + s.name + "'";
            Point pt;
            bool found = false;
            for (int b = 0; b < model.numBodies(); ++b)
                if (model.bodyNames()[b] == s.body) {
                    pt.body = b;
                    found = true;
                }
            if (!found)
                fail(at, " is on body '", s.body, "', which is not in model '", model.name(), "'");
            if (!s.location.allFinite()) fail(at, " has a non-finite location");
            pt.location = s.location;
            pt.kind = static_cast<int>(s.kind);
            if (s.kind == PathPointSpec::Kind::Conditional) {
                pt.coordinate = coordinate(s.coordinate, at);
                pt.rangeMin = s.rangeMin;
                pt.rangeMax = s.rangeMax;
            }
            if (s.kind == PathPointSpec::Kind::Moving) {
                const std::string* cs[3] = {&s.xCoordinate, &s.yCoordinate, &s.zCoordinate};
                const FunctionSpec* fs[3] = {&s.xLocation, &s.yLocation, &s.zLocation};
                for (int a = 0; a < 3; ++a) {
                    pt.axisCoordinate[a] = cs[a]->empty() ? -1 : coordinate(*cs[a], at);
                    pt.axisFunction[a] = Function1D(*fs[a]);
                }
            }
            p.points.push_back(std::move(pt));
        }
        const int np = static_cast<int>(p.points.size());
        for (const PathWrapSpec& ws : ps.wraps) {
            const std::string at = who + " PathWrap over '" + ws.wrapObject + "'";
            int obj = -1;
            for (size_t j = 0; j < wrapObjects.size(); ++j)
                if (wrapObjects[j].name == ws.wrapObject) {
                    obj = static_cast<int>(j);
                    break;
                }
            if (obj < 0) {
                for (const auto& [name, type] : unsupported)
                    if (name == ws.wrapObject)
                        fail(
                            who, " wraps over <", type, "> '", name,
                            "': unsupported wrap object type (supported: WrapCylinder, WrapSphere, "
                            "WrapEllipsoid)");
                std::string known;
                for (const WrapObjectSpec& o : wrapObjects)
                    known += (known.empty() ? "" : ", ") + o.name;
                fail(at, ": no wrap object of that name in model '", model.name(), "' (",
                     known.empty() ? std::string("it has none") : "it has: " + known, ")");
            }
            if (surfaceOf[obj] < 0) {
                surfaceOf[obj] = static_cast<int>(surfaces_.size());
                surfaces_.push_back(resolveWrapSurface(model, wrapObjects[obj], who));
            }
            PathWrapUse use;
            use.surface = surfaceOf[obj];
            use.method = parseWrapMethod(ws.method, at);
            use.rangeBegin = ws.rangeBegin;
            use.rangeEnd = ws.rangeEnd;
            const int b = use.rangeBegin < 1 ? 1 : use.rangeBegin,
                      e = use.rangeEnd < 1 ? np : use.rangeEnd;
            if (b > np || e > np || b > e)
                fail(at, ": range (", ws.rangeBegin, ", ", ws.rangeEnd, ") is not within the ", np,
                     " path points (1-based; -1 for the first or last)");
            p.wraps.push_back(use);
        }
        paths_.push_back(std::move(p));
    }
}

Eigen::Vector3d PathSet::localLocation(const Point& pt, const Eigen::VectorXd& q) const {
    if (pt.kind != 2) return pt.location;
    Eigen::Vector3d r;
    for (int a = 0; a < 3; ++a)
        r[a] = pt.axisFunction[a].value(pt.axisCoordinate[a] >= 0 ? q[pt.axisCoordinate[a]] : 0.0);
    return r;
}

void PathSet::gather(const Model& model, const Data& data, const Path& p) const {
    current_.clear();
    activeFlags_.assign(p.points.size(), 0);
    for (size_t j = 0; j < p.points.size(); ++j) {
        const Point& pt = p.points[j];
        // OpenSim's ConditionalPathPoint is active while range[0] <= q <= range[1].
        if (pt.kind == 1) {
            const double v = data.q[pt.coordinate];
            if (v < pt.rangeMin || v > pt.rangeMax) continue;
        }
        activeFlags_[j] = 1;
        WrappedPathPoint w;
        w.body = pt.body;
        w.local = localLocation(pt, data.q);
        w.position = calcStationPosition(model, data, pt.body, w.local);
        w.ground = w.position;
        w.pathPoint = static_cast<int>(j);
        current_.push_back(w);
    }
    applyPathWraps(model, data, surfaces_, p.wraps, activeFlags_, current_);
}

void PathSet::computeLengths(const Model& model, const Data& data,
                             Eigen::Ref<Eigen::VectorXd> lengths) const {
    checkSize("lengths", lengths.size(), size());
    for (int k = 0; k < size(); ++k) {
        gather(model, data, paths_[k]);
        lengths[k] = wrappedPathLength(current_);
    }
}

void PathSet::computeSpeeds(const Model& model, const Data& data,
                            Eigen::Ref<Eigen::VectorXd> speeds) const {
    checkSize("speeds", speeds.size(), size());
    std::vector<Eigen::Vector3d> vel;
    for (int k = 0; k < size(); ++k) {
        const Path& path = paths_[k];
        gather(model, data, path);
        // Velocity of each point: body motion, plus a moving point's own motion in its body.
        vel.resize(current_.size());
        for (size_t i = 0; i < current_.size(); ++i) {
            const WrappedPathPoint& w = current_[i];
            vel[i] = calcStationVelocity(model, data, w.body, w.local);
            if (w.pathPoint < 0) continue;
            const Point& pt = path.points[w.pathPoint];
            if (pt.kind == 2) {
                Eigen::Vector3d dloc = Eigen::Vector3d::Zero();
                for (int a = 0; a < 3; ++a)
                    if (pt.axisCoordinate[a] >= 0)
                        dloc[a] = pt.axisFunction[a].derivative(data.q[pt.axisCoordinate[a]], 1) *
                                  data.u[pt.axisCoordinate[a]];
                vel[i] += calcBodyTransform(model, data, pt.body).linear() * dloc;
            }
        }
        // OpenSim's Point::calcSpeedBetween over all consecutive points. A segment on a surface is
        // fixed in the surface's body, so it adds nothing, except where OpenSim measures its ends
        // at different iterations (WrappedPathPoint::ground).
        double s = 0.0;
        for (size_t i = 1; i < current_.size(); ++i) {
            const Eigen::Vector3d d = current_[i].ground - current_[i - 1].ground;
            const Eigen::Vector3d dv = vel[i] - vel[i - 1];
            const double n = d.norm();
            s += n < std::numeric_limits<double>::epsilon() ? dv.norm() : dv.dot(d / n);
        }
        speeds[k] = s;
    }
}

void PathSet::computeMomentArms(const Model& model, Data& data,
                                Eigen::Ref<Eigen::MatrixXd> R) const {
    momentArms(model, data, R, nullptr);
}

void PathSet::computeLengthsAndMomentArms(const Model& model, Data& data,
                                          Eigen::Ref<Eigen::VectorXd> lengths,
                                          Eigen::Ref<Eigen::MatrixXd> R) const {
    checkSize("lengths", lengths.size(), size());
    momentArms(model, data, R, &lengths);
}

void PathSet::momentArms(const Model& model, Data& data, Eigen::Ref<Eigen::MatrixXd> R,
                         Eigen::Ref<Eigen::VectorXd>* lengths) const {
    if (R.rows() != size() || R.cols() != model.nu())
        fail("moment-arm matrix has shape (", R.rows(), ", ", R.cols(), "); expected (", size(),
             ", ", model.nu(), ")");
    for (int k = 0; k < size(); ++k) {
        const Path& path = paths_[k];
        gather(model, data, path);
        if (lengths) (*lengths)[k] = wrappedPathLength(current_);
        // A unit tension pulls the two ends of each segment between different bodies toward each
        // other; the generalized force it makes is the moment-arm row: r = -dl/du = J^T f
        // (Delp & Loan 1995; OpenSim GeometryPath::produceForces and MomentArmSolver). Tangent
        // points are fixed on their surface's body; a moving path point adds the work of its
        // motion in its body.
        // neuromech's own J^T (rigid_body_tree), no Simbody state needed; allocation-free: the
        // forces are summed per body (ground Plücker coordinates), then each loaded body's
        // wrench is carried down its own chain of joints only (body_wrench_jacobian.hpp).
        Eigen::VectorXd& row = data.generalizedForces;  // scratch [nu], copied into R's row
        row.setZero();
        auto addForce = [&](const WrappedPathPoint& w, const Eigen::Vector3d& f) {
            if (!wrenchUsed_[w.body]) {
                wrenchUsed_[w.body] = 1;
                wrench_[w.body].setZero();
                loaded_.push_back(w.body);  // reserved for every body: no allocation
            }
            // A path point's position is gather's calcStationPosition at w.local (the same
            // bits); a tangent point's is recomputed from w.local on its body.
            wrench_[w.body] += calcPluckerForce(
                w.pathPoint >= 0 ? w.position : calcStationPosition(model, data, w.body, w.local),
                f);
            if (w.pathPoint < 0) return;
            const Point& pt = path.points[w.pathPoint];
            if (pt.kind != 2) return;
            const Eigen::Vector3d fb =
                calcBodyTransform(model, data, pt.body).linear().transpose() * f;
            for (int a = 0; a < 3; ++a)
                if (pt.axisCoordinate[a] >= 0)
                    row[pt.axisCoordinate[a]] +=
                        fb[a] * pt.axisFunction[a].derivative(data.q[pt.axisCoordinate[a]], 1);
        };
        loaded_.clear();
        for (size_t i = 0; i + 1 < current_.size(); ++i) {
            const WrappedPathPoint &a = current_[i], &b = current_[i + 1];
            if (a.body == b.body) continue;
            const Eigen::Vector3d d = b.ground - a.ground;
            const double n = d.norm();
            if (n < SimTK::SignificantReal) continue;  // coincident points: OpenSim gives NaN
            addForce(a, d / n);
            addForce(b, -d / n);
        }
        for (int b : loaded_) {
            addBodyWrenchGeneralizedForces(model, data, b, wrench_[b], row);
            wrenchUsed_[b] = 0;
        }
        R.row(k) = row.transpose();
    }
}

const std::vector<WrappedPathPoint>& PathSet::currentPath(const Model& model, const Data& data,
                                                          int i) const {
    if (i < 0 || i >= size()) failIndex("path index ", i, " out of range [0, ", size(), ")");
    gather(model, data, paths_[i]);
    return current_;
}

Eigen::MatrixXd PathSet::activePoints(const Model& model, const Data& data, int i) const {
    const std::vector<WrappedPathPoint>& c = currentPath(model, data, i);
    Eigen::MatrixXd P(c.size(), 3);
    for (size_t k = 0; k < c.size(); ++k) P.row(k) = c[k].ground.transpose();
    return P;
}

}  // namespace neuromech
