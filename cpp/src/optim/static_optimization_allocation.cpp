#include "neuromech/optim/static_optimization_allocation.hpp"

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/kinematics.hpp"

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
    double reserveOptimalForce, std::optional<MuscleSet> passiveMuscles)
    : model_(std::move(model)), paths_(std::move(paths)), passive_(std::move(passiveMuscles)) {
    if (!model_) fail("StaticOptimizationAllocation: null model");
    ownData_ = std::make_unique<Data>(*model_);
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
    if (passive_) {
        if (passive_->size() != nm_)
            fail("StaticOptimizationAllocation: ", nm_,
                 " passive muscles expected (one per allocated muscle); got ", passive_->size());
        // Activations above the minimum one, whose force is counted as known.
        minActivation_.resize(nm_);
        for (int j = 0; j < nm_; ++j) minActivation_[j] = passive_->spec(j).minimumActivation;
        hi.head(nm_).array() -= minActivation_.array();
        aEst_ = Eigen::VectorXd::Zero(nm_);
        ePrev_ = Eigen::VectorXd::Zero(nm_);
        initialize(*model_);
    }
    lo.tail(nr_).setConstant(-1e9);
    hi.tail(nr_).setConstant(1e9);
    // The trial counts the passive muscles' forces at activation 0 as known, from the same
    // lengths, speeds and moment arms as its frame.
    trial_ = std::make_unique<StaticOptimizationTrial>(
        *model_, paths_, std::move(pathRows), std::move(maxIsometricForce), std::move(physiology),
        reserves(reserveCoordinates, reserveOptimalForce), lo, hi, passive_);
    x_ = Eigen::VectorXd::Zero(nm_ + nr_);
    force_ = Eigen::VectorXd::Zero(nm_ + nr_);
}

void StaticOptimizationAllocation::initialize(const Model& model) {
    if (model.nq() != model_->nq() || model.nu() != model_->nu())
        fail("StaticOptimizationAllocation: built for a model with nq = ", model_->nq(),
             ", nu = ", model_->nu(), "; the simulated one has nq = ", model.nq(),
             ", nu = ", model.nu());
    started_ = false;
    if (passive_) {
        for (int j = 0; j < nm_; ++j)
            aEst_[j] =
                std::clamp(aInitial_.size() ? aInitial_[j] : passive_->spec(j).defaultActivation,
                           minActivation_[j], 1.0);
        aLast_ = aEst_;
    }
}

void StaticOptimizationAllocation::setForwardForces(bool on) {
    if (on && !passive_)
        fail(
            "StaticOptimizationAllocation::setForwardForces: needs the passive muscles "
            "(passive = true), whose forces it linearizes");
    forwardOn_ = on;
    if (!on) trial_->linearizeAt(Eigen::VectorXd());
}

void StaticOptimizationAllocation::setInitialActivations(const Eigen::VectorXd& activations) {
    if (activations.size() != 0 && activations.size() != nm_)
        fail("StaticOptimizationAllocation::setInitialActivations: ", nm_,
             " activations expected (or none); got ", activations.size());
    aInitial_ = activations;
    if (passive_) initialize(*model_);
}

void StaticOptimizationAllocation::setActivationLead(double lead) {
    if (!(lead >= 0.0))
        fail("StaticOptimizationAllocation::setActivationLead: lead must be >= 0 s; got ", lead);
    if (lead > 0.0 && !passive_)
        fail(
            "StaticOptimizationAllocation::setActivationLead: needs the passive muscles "
            "(passive = true), whose activation dynamics it inverts");
    lead_ = lead;
}

void StaticOptimizationAllocation::propagateActivations(double dt) {
    // RK4 with the excitations held (zero-order hold, as the simulation applies them).
    const int steps = 4;
    const double h = dt / steps;
    for (int j = 0; j < nm_; ++j) {
        const double e = ePrev_[j];
        double a = aEst_[j];
        for (int k = 0; k < steps; ++k) {
            const double k1 = passive_->activationDerivative(j, e, a);
            const double k2 = passive_->activationDerivative(j, e, a + 0.5 * h * k1);
            const double k3 = passive_->activationDerivative(j, e, a + 0.5 * h * k2);
            const double k4 = passive_->activationDerivative(j, e, a + h * k3);
            a += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
        }
        aEst_[j] = a;
    }
}

double StaticOptimizationAllocation::leadExcitation(int j, double target) const {
    const double a = aEst_[j];
    const double want = (target - a) / lead_;
    double lo = minActivation_[j], hi = 1.0;
    // da/dt increases with the excitation; the bounds give the reachable rates.
    if (passive_->activationDerivative(j, hi, a) <= want) return hi;
    if (passive_->activationDerivative(j, lo, a) >= want) return lo;
    for (int it = 0; it < 50 && hi - lo > 1e-12; ++it) {
        const double mid = 0.5 * (lo + hi);
        (passive_->activationDerivative(j, mid, a) < want ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

void StaticOptimizationAllocation::allocate(const ControllerInput& in,
                                            const Eigen::VectorXd& tauDesired,
                                            ControllerOutput& out) {
    // This allocation's model at the input's state (its own kinematics for another model's).
    Data* data = in.data;
    if (in.model != model_.get()) {
        if (!in.q || !in.u) fail("StaticOptimizationAllocation: the input has no state (q, u)");
        setState(*model_, *ownData_, *in.q, *in.u);
        data = ownData_.get();
    }
    if (forwardOn_) trial_->linearizeAt(aLast_);
    report_ = trial_->solveTorque(*data, tauDesired, x_, force_);
    if (passive_) aLast_ = x_.head(nm_) + minActivation_;
    ++steps_;
    if (report_.status != BoundedQPResult::Status::Optimal) {
        if (failures_ == 0) firstFailureTime_ = in.time, firstFailureStatus_ = report_.status;
        ++failures_;
    }
    maxResidual_ = std::fmax(maxResidual_, report_.torqueResidual);
    for (int k = 0; k < nr_; ++k) maxReserve_ = std::fmax(maxReserve_, std::abs(force_[nm_ + k]));
    if (out.excitations.size() == nm_) {
        // Muscle-driven: the muscles make their own forces; only the reserves are torques.
        out.excitations = x_.head(nm_);
        // On top of the minimum activation already counted with the passive forces.
        if (passive_) out.excitations += minActivation_;
        if (lead_ > 0.0) {
            if (started_) propagateActivations(in.time - tPrev_);
            for (int j = 0; j < nm_; ++j)
                out.excitations[j] = passive_->spec(j).ignoreActivationDynamics
                                         ? out.excitations[j]
                                         : leadExcitation(j, out.excitations[j]);
            ePrev_ = out.excitations;
            tPrev_ = in.time;
            started_ = true;
        }
        out.tau.noalias() = trial_->A().rightCols(nr_) * x_.tail(nr_);
    } else {
        out.tau.noalias() = trial_->A() * x_;
        if (passive_) out.tau += trial_->knownTorque();
    }
}

}  // namespace neuromech
