#include "neuromech/muscle/geometry_path.hpp"

#include <Simbody.h>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/frame_math.hpp"
#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

PathSet::PathSet(const Model& model, const std::vector<PathSpec>& paths,
                 const std::vector<std::string>& names)
    : names_(names) {
    if (names.size() != paths.size())
        fail("PathSet: ", paths.size(), " paths but ", names.size(), " names");
    auto coordinate = [&](const std::string& c, const std::string& at) {
        for (int i = 0; i < model.nq(); ++i)
            if (model.coordinateNames()[i] == c) return i;
        fail(at, " refers to coordinate '", c, "', which is not in model '", model.name(), "'");
    };
    for (size_t k = 0; k < paths.size(); ++k) {
        const PathSpec& ps = paths[k];
        const std::string who = "muscle '" + names[k] + "'";
        if (ps.points.size() < 2)
            fail(who, " has ", ps.points.size(), " path point(s); a path needs at least 2");
        if (!ps.wraps.empty())
            fail(who, " wraps over '", ps.wraps[0].wrapObject,
                 "': wrapping surfaces are not implemented yet (straight-line paths only)");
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
            if (!found) fail(at, " is on body '", s.body, "', which is not in model '", model.name(), "'");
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
    active_.clear();
    local_.clear();
    ground_.clear();
    for (const Point& pt : p.points) {
        // OpenSim's ConditionalPathPoint is active while range[0] <= q <= range[1].
        if (pt.kind == 1) {
            const double v = data.q[pt.coordinate];
            if (v < pt.rangeMin || v > pt.rangeMax) continue;
        }
        active_.push_back(&pt);
        local_.push_back(localLocation(pt, data.q));
        ground_.push_back(calcStationPosition(model, data, pt.body, local_.back()));
    }
}

void PathSet::computeLengths(const Model& model, const Data& data,
                             Eigen::Ref<Eigen::VectorXd> lengths) const {
    checkSize("lengths", lengths.size(), size());
    for (int k = 0; k < size(); ++k) {
        gather(model, data, paths_[k]);
        double l = 0.0;
        for (size_t i = 1; i < ground_.size(); ++i) l += (ground_[i] - ground_[i - 1]).norm();
        lengths[k] = l;
    }
}

void PathSet::computeSpeeds(const Model& model, const Data& data,
                            Eigen::Ref<Eigen::VectorXd> speeds) const {
    checkSize("speeds", speeds.size(), size());
    for (int k = 0; k < size(); ++k) {
        gather(model, data, paths_[k]);
        // Velocity of each active point: body motion plus the moving point's own motion.
        std::vector<Eigen::Vector3d> vel(ground_.size());
        for (size_t i = 0; i < ground_.size(); ++i) {
            const Point& pt = *active_[i];
            vel[i] = calcStationVelocity(model, data, pt.body, local_[i]);
            if (pt.kind == 2) {
                Eigen::Vector3d dloc = Eigen::Vector3d::Zero();
                for (int a = 0; a < 3; ++a)
                    if (pt.axisCoordinate[a] >= 0)
                        dloc[a] = pt.axisFunction[a].derivative(data.q[pt.axisCoordinate[a]], 1) *
                                  data.u[pt.axisCoordinate[a]];
                vel[i] += calcBodyTransform(model, data, pt.body).linear() * dloc;
            }
        }
        double s = 0.0;
        for (size_t i = 1; i < ground_.size(); ++i) {
            const Eigen::Vector3d d = ground_[i] - ground_[i - 1];
            s += d.dot(vel[i] - vel[i - 1]) / d.norm();
        }
        speeds[k] = s;
    }
}

void PathSet::computeMomentArms(const Model& model, Data& data, Eigen::Ref<Eigen::MatrixXd> R) const {
    if (R.rows() != size() || R.cols() != model.nu())
        fail("moment-arm matrix has shape (", R.rows(), ", ", R.cols(), "); expected (", size(), ", ",
             model.nu(), ")");
    for (int k = 0; k < size(); ++k) {
        gather(model, data, paths_[k]);
        // A unit tension pulls each point toward its neighbours; the generalized force it makes
        // is the moment-arm row: r = -dl/du = J^T f (Delp & Loan 1995; OpenSim MomentArmSolver).
        data.sbBodyForces.setToZero();
        Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(model.nu());
        const size_t n = ground_.size();
        for (size_t i = 0; i < n; ++i) {
            Eigen::Vector3d f = Eigen::Vector3d::Zero();
            if (i > 0) f += (ground_[i - 1] - ground_[i]).normalized();
            if (i + 1 < n) f += (ground_[i + 1] - ground_[i]).normalized();
            const Point& pt = *active_[i];
            const SimTK::MobilizedBody& mb = model.mobilizedBody(pt.body);
            const SimTK::Vec3 r = mb.getBodyRotation(data.state) * toSimTK(local_[i]);
            data.sbBodyForces[mb.getMobilizedBodyIndex()] +=
                SimTK::SpatialVec(r % toSimTK(f), toSimTK(f));
            if (pt.kind == 2) {
                // The point also moves with its coordinates inside the body frame.
                const Eigen::Vector3d fb = calcBodyTransform(model, data, pt.body).linear().transpose() * f;
                for (int a = 0; a < 3; ++a)
                    if (pt.axisCoordinate[a] >= 0)
                        row[pt.axisCoordinate[a]] +=
                            fb[a] * pt.axisFunction[a].derivative(data.q[pt.axisCoordinate[a]], 1);
            }
        }
        model.matter().multiplyBySystemJacobianTranspose(data.state, data.sbBodyForces, data.sbTmp);
        for (int j = 0; j < model.nu(); ++j) R(k, j) = row[j] + data.sbTmp[j];
    }
}

Eigen::MatrixXd PathSet::activePoints(const Model& model, const Data& data, int i) const {
    if (i < 0 || i >= size()) failIndex("path index ", i, " out of range [0, ", size(), ")");
    gather(model, data, paths_[i]);
    Eigen::MatrixXd P(ground_.size(), 3);
    for (size_t k = 0; k < ground_.size(); ++k) P.row(k) = ground_[k].transpose();
    return P;
}

}  // namespace neuromech
