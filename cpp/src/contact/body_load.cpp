#include "neuromech/contact/body_load.hpp"

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

PointTrackingSpringDamper::PointTrackingSpringDamper(const Model& model, std::string name,
                                                     const std::string& body,
                                                     const Eigen::Vector3d& point, double stiffness,
                                                     double damping, const Eigen::VectorXd& times,
                                                     const Eigen::MatrixXd& positions)
    : name_(std::move(name)), point_(point), k_(stiffness), c_(damping) {
    const std::string where = message("spring-damper '", name_, "'");
    if (!(stiffness >= 0) || !std::isfinite(stiffness))
        fail(where, ": stiffness must be >= 0, got ", stiffness);
    if (!(damping >= 0) || !std::isfinite(damping))
        fail(where, ": damping must be >= 0, got ", damping);
    const auto& names = model.bodyNames();
    const auto it = std::find(names.begin(), names.end(), body);
    if (it == names.end() || it == names.begin())
        fail(where, ": body '", body, "' is not a (non-ground) body of model '", model.name(), "'");
    body_ = static_cast<int>(it - names.begin());
    if (positions.cols() != 3 || positions.rows() != times.size() || times.size() < 1)
        fail(where, ": the trajectory needs times [n] and positions [n x 3], got ", times.size(),
             " and ", positions.rows(), " x ", positions.cols());
    if (times.size() == 1) {
        fixed_ = true;
        fixedPoint_ = positions.row(0).transpose();
    } else {
        spline_ = NaturalCubicSpline(times, positions);
    }
}

void PointTrackingSpringDamper::calcReference(double t, Eigen::Vector3d& position,
                                              Eigen::Vector3d& velocity) const {
    if (fixed_) {
        position = fixedPoint_;
        velocity.setZero();
        return;
    }
    spline_.evaluate(t, 0, position);
    spline_.evaluate(t, 1, velocity);
}

void PointTrackingSpringDamper::addBodyForces(const Model& model, const Data& data, double t,
                                              BodyForces& forces) const {
    Eigen::Vector3d r, rdot;
    calcReference(t, r, rdot);
    const Eigen::Vector3d p = data.tree.p[body_] + data.tree.R[body_] * point_;
    const Eigen::Vector3d v = stationVelocity(data.tree, body_, point_);
    const Eigen::Vector3d f = k_ * (r - p) + c_ * (rdot - v);
    const Eigen::Vector3d arm = p - data.tree.p[body_];
    forces.row(body_).head<3>() += arm.cross(f).transpose();
    forces.row(body_).tail<3>() += f.transpose();
}

}  // namespace neuromech
