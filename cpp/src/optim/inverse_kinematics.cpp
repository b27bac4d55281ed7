#include "neuromech/optim/inverse_kinematics.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

InverseKinematicsSolver::InverseKinematicsSolver(const Model& model, std::vector<int> markers,
                                                 std::vector<double> markerWeights,
                                                 std::vector<int> coordinates,
                                                 std::vector<double> coordinateWeights,
                                                 InverseKinematicsSettings settings)
    : model_(model),
      markers_(std::move(markers)),
      coords_(std::move(coordinates)),
      settings_(settings) {
    if (markers_.size() != markerWeights.size())
        fail("inverse kinematics: ", markers_.size(), " markers but ", markerWeights.size(),
             " weights");
    if (coords_.size() != coordinateWeights.size())
        fail("inverse kinematics: ", coords_.size(), " coordinate tasks but ",
             coordinateWeights.size(), " weights");
    for (size_t i = 0; i < markers_.size(); ++i) {
        if (markers_[i] < 0 || markers_[i] >= model.numMarkers())
            failIndex("inverse kinematics: marker index ", markers_[i], " out of range [0, ",
                      model.numMarkers(), ")");
        if (!(markerWeights[i] > 0) || !std::isfinite(markerWeights[i]))
            fail("inverse kinematics: marker '", model.markerNames()[markers_[i]], "' has weight ",
                 markerWeights[i], "; expected a finite value > 0");
    }
    for (size_t j = 0; j < coords_.size(); ++j) {
        if (coords_[j] < 0 || coords_[j] >= model.nq())
            failIndex("inverse kinematics: coordinate index ", coords_[j], " out of range [0, ",
                      model.nq(), ")");
        if (!(coordinateWeights[j] > 0) || !std::isfinite(coordinateWeights[j]))
            fail("inverse kinematics: coordinate task '", model.coordinateNames()[coords_[j]],
                 "' has weight ", coordinateWeights[j], "; expected a finite value > 0");
    }
    for (const JointSpec& j : model.spec().joints)
        if (j.type == JointType::Ball || j.type == JointType::Free)
            fail("inverse kinematics: joint '", j.name,
                 "' is a Ball/Free joint whose speeds are not coordinate rates; not supported yet");
    wm_ = Eigen::Map<Eigen::VectorXd>(markerWeights.data(), markerWeights.size());
    wc_ = Eigen::Map<Eigen::VectorXd>(coordinateWeights.data(), coordinateWeights.size());
    const int n = model.nq(), m = static_cast<int>(3 * markers_.size() + coords_.size());
    J_.setZero(m, n);
    JtJ_.setZero(n, n);
    A_.setZero(n, n);
    Ji_.setZero(3, n);
    r_.setZero(m);
    Jtr_.setZero(n);
    dq_.setZero(n);
    qtry_.setZero(n);
    errors_.setZero(markers_.size());
}

double InverseKinematicsSolver::evaluate(Data& data, const Eigen::VectorXd& q,
                                         const Eigen::Ref<const Eigen::MatrixXd>& targets,
                                         const Eigen::Ref<const Eigen::VectorXd>& coordTargets,
                                         bool withJacobian) {
    setPosition(model_, data, q);
    computeMarkerPositions(model_, data);
    double cost = 0.0;
    for (size_t i = 0; i < markers_.size(); ++i) {
        const auto x = targets.row(static_cast<Eigen::Index>(i));
        if (!x.allFinite()) {
            r_.segment<3>(3 * i).setZero();
            if (withJacobian) J_.middleRows<3>(3 * i).setZero();
            errors_[i] = std::numeric_limits<double>::quiet_NaN();
            continue;
        }
        const double s = std::sqrt(wm_[i]);
        const Eigen::Vector3d d = data.markers.row(markers_[i]).transpose() - x.transpose();
        r_.segment<3>(3 * i) = s * d;
        errors_[i] = d.norm();
        cost += wm_[i] * d.squaredNorm();
        if (withJacobian) {
            calcStationJacobian(model_, data, model_.markerBody(markers_[i]),
                                model_.markerLocation(markers_[i]), Ji_);
            J_.middleRows<3>(3 * i) = s * Ji_;
        }
    }
    const int off = static_cast<int>(3 * markers_.size());
    for (size_t j = 0; j < coords_.size(); ++j) {
        const double s = std::sqrt(wc_[j]);
        const double d = q[coords_[j]] - coordTargets[j];
        r_[off + j] = s * d;
        cost += wc_[j] * d * d;
        if (withJacobian) {
            J_.row(off + j).setZero();
            J_(off + j, coords_[j]) = s;
        }
    }
    return cost;
}

InverseKinematicsReport InverseKinematicsSolver::solve(
    Data& data, Eigen::Ref<Eigen::VectorXd> q, const Eigen::Ref<const Eigen::MatrixXd>& targets,
    const Eigen::Ref<const Eigen::VectorXd>& coordTargets) {
    checkSize("q", q.size(), model_.nq());
    if (targets.rows() != static_cast<long>(markers_.size()) || targets.cols() != 3)
        fail("inverse kinematics: targets have shape (", targets.rows(), ", ", targets.cols(),
             "); expected (", markers_.size(), ", 3)");
    checkSize("coordinate targets", coordTargets.size(), static_cast<long>(coords_.size()));
    if (!q.allFinite()) fail("inverse kinematics: the initial q is not finite");
    InverseKinematicsReport rep;
    Eigen::VectorXd qk = q;
    double cost = evaluate(data, qk, targets, coordTargets, true);
    double lambda = settings_.initialDamping;
    for (rep.iterations = 0; rep.iterations < settings_.maxIterations; ++rep.iterations) {
        JtJ_.noalias() = J_.transpose() * J_;
        Jtr_.noalias() = J_.transpose() * r_;
        bool accepted = false;
        for (int tries = 0; tries < 30 && !accepted; ++tries) {
            A_ = JtJ_;
            for (int k = 0; k < A_.rows(); ++k) A_(k, k) += lambda * std::max(JtJ_(k, k), 1e-12);
            dq_ = A_.ldlt().solve(-Jtr_);
            qtry_ = qk + dq_;
            const double c = evaluate(data, qtry_, targets, coordTargets, false);
            if (c <= cost) {
                accepted = true;
                const double decrease = cost - c;
                qk = qtry_;
                cost = evaluate(data, qk, targets, coordTargets, true);
                lambda = std::max(lambda * 0.1, 1e-15);
                if (dq_.cwiseAbs().maxCoeff() < settings_.stepTolerance ||
                    decrease <= settings_.costTolerance * std::max(cost, 1e-300)) {
                    rep.converged = true;
                }
            } else {
                lambda *= 10.0;
            }
        }
        if (!accepted) {
            // No decrease possible at any damping: at a minimum to machine precision.
            rep.converged = Jtr_.cwiseAbs().maxCoeff() < 1e-8;
            break;
        }
        if (rep.converged) break;
    }
    evaluate(data, qk, targets, coordTargets, false);
    q = qk;
    rep.cost = cost;
    double sum = 0.0;
    for (int i = 0; i < errors_.size(); ++i) {
        if (std::isnan(errors_[i])) continue;
        ++rep.markersUsed;
        sum += errors_[i] * errors_[i];
        if (errors_[i] > rep.maxMarkerError) {
            rep.maxMarkerError = errors_[i];
            rep.maxErrorMarker = i;
        }
    }
    rep.rmsMarkerError = rep.markersUsed ? std::sqrt(sum / rep.markersUsed) : 0.0;
    return rep;
}

}  // namespace neuromech
