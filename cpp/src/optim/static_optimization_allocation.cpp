#include "neuromech/optim/static_optimization_allocation.hpp"

#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {

std::vector<SOActuatorSpec> reserves(const std::vector<int>& coords, double fopt) {
    std::vector<SOActuatorSpec> out;
    for (int c : coords) {
        SOActuatorSpec a;
        a.kind = SOActuatorSpec::Kind::Coordinate;
        a.coordinate = c;
        a.optimalForce = fopt;
        out.push_back(a);
    }
    return out;
}

}  // namespace

StaticOptimizationAllocation::StaticOptimizationAllocation(
    ModelPtr model, PathSet paths, std::vector<int> pathRows, Eigen::VectorXd maxIsometricForce,
    std::optional<InextensibleTendonForce> physiology, std::vector<int> reserveCoordinates,
    double reserveOptimalForce)
    : model_(std::move(model)), paths_(std::move(paths)) {
    if (!model_) fail("StaticOptimizationAllocation: null model");
    if (!(reserveOptimalForce > 0))
        fail("StaticOptimizationAllocation: reserve optimal force must be > 0; got ",
             reserveOptimalForce);
    for (int c : reserveCoordinates)
        if (c < 0 || c >= model_->nu())
            failIndex("StaticOptimizationAllocation: reserve coordinate ", c, " outside [0, ",
                      model_->nu(), ")");
    nm_ = static_cast<int>(pathRows.size());
    nr_ = static_cast<int>(reserveCoordinates.size());
    Eigen::VectorXd lo(nm_ + nr_), hi(nm_ + nr_);
    lo.head(nm_).setZero();
    hi.head(nm_).setOnes();
    lo.tail(nr_).setConstant(-1e9);
    hi.tail(nr_).setConstant(1e9);
    trial_ = std::make_unique<StaticOptimizationTrial>(
        *model_, paths_, std::move(pathRows), std::move(maxIsometricForce), std::move(physiology),
        reserves(reserveCoordinates, reserveOptimalForce), lo, hi);
    x_ = Eigen::VectorXd::Zero(nm_ + nr_);
    force_ = Eigen::VectorXd::Zero(nm_ + nr_);
}

void StaticOptimizationAllocation::allocate(const ControllerInput& in,
                                            const Eigen::VectorXd& tauDesired,
                                            ControllerOutput& out) {
    report_ = trial_->solveTorque(*in.data, tauDesired, x_, force_);
    ++steps_;
    if (report_.status != BoundedQPResult::Status::Optimal) ++failures_;
    maxResidual_ = std::fmax(maxResidual_, report_.torqueResidual);
    for (int k = 0; k < nr_; ++k) maxReserve_ = std::fmax(maxReserve_, std::abs(force_[nm_ + k]));
    if (out.excitations.size() == nm_) {
        // Muscle-driven: the muscles make their own forces; only the reserves are torques.
        out.excitations = x_.head(nm_);
        out.tau.noalias() = trial_->A().rightCols(nr_) * x_.tail(nr_);
    } else {
        out.tau.noalias() = trial_->A() * x_;
    }
}

}  // namespace neuromech
