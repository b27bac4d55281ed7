#include "neuromech/optim/static_optimization_trial.hpp"

#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/body_wrench_jacobian.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

namespace {
// The activation step of the forward muscles' central-difference slope (linearizeAt).
constexpr double kSlopeStep = 1e-4;
}  // namespace

StaticOptimizationTrial::StaticOptimizationTrial(const Model& model, const PathSet& paths,
                                                 std::vector<int> pathRows,
                                                 Eigen::VectorXd maxIsometricForce,
                                                 std::optional<InextensibleTendonForce> physiology,
                                                 std::vector<SOActuatorSpec> actuators,
                                                 Eigen::VectorXd lo, Eigen::VectorXd hi,
                                                 std::optional<MuscleSet> knownForces)
    : model_(model),
      paths_(paths),
      rows_(std::move(pathRows)),
      fmax_(std::move(maxIsometricForce)),
      physiology_(std::move(physiology)),
      known_(std::move(knownForces)),
      actuators_(std::move(actuators)),
      lo_(std::move(lo)),
      hi_(std::move(hi)),
      nu_(model.nu()),
      nm_(static_cast<int>(rows_.size())),
      na_(static_cast<int>(actuators_.size())),
      qp_(model.nu(), nm_ + na_) {
    const int n = nm_ + na_;
    if (n == 0) fail("static optimization: no muscles and no actuators");
    checkSize("maximum isometric forces", fmax_.size(), nm_);
    checkSize("lower bounds", lo_.size(), n);
    checkSize("upper bounds", hi_.size(), n);
    for (int r : rows_)
        if (r < 0 || r >= paths.size())
            failIndex("path row ", r, " out of range [0, ", paths.size(), ")");
    if (physiology_ && physiology_->size() != nm_)
        fail("static optimization: physiology has ", physiology_->size(), " muscles, expected ",
             nm_);
    if (known_ && !physiology_)
        fail("static optimization: known muscle forces need the muscles' physiology");
    if (known_ && known_->size() != nm_)
        fail("static optimization: known forces of ", known_->size(), " muscles, expected ", nm_);
    for (const SOActuatorSpec& a : actuators_) {
        if (a.kind == SOActuatorSpec::Kind::Coordinate && (a.coordinate < 0 || a.coordinate >= nu_))
            failIndex("actuator coordinate ", a.coordinate, " out of range [0, ", nu_, ")");
        if (a.kind != SOActuatorSpec::Kind::Coordinate &&
            (a.body < 0 || a.body >= model.numBodies()))
            failIndex("actuator body ", a.body, " out of range [0, ", model.numBodies(), ")");
    }
    R_.setZero(paths.size(), nu_);
    A_.setZero(nu_, n);
    lengths_.setZero(paths.size());
    speeds_.setZero(paths.size());
    lm_.setZero(nm_);
    vm_.setZero(nm_);
    fopt_ = fmax_;
    tau_.setZero(nu_);
    tauKnown_.setZero(nu_);
    known0_.setZero(nm_);
    linearAt_.setZero(nm_);  // sized once: linearizeAt copies without allocating
    rhs_.setZero(nu_);
    w_.setOnes(n);
    mu_.setZero(n);
    external_.setZero(model.numBodies(), 6);
}

SOFrameReport StaticOptimizationTrial::solveFrame(
    Data& data, double t, const Eigen::Ref<const Eigen::VectorXd>& q,
    const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& qdd,
    const ExternalLoads& loads, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> force) {
    setState(model_, data, q, u);
    external_.setZero();
    loads.addBodyForces(model_, data, t, external_);
    return frame(data, &external_, qdd, x, force);
}

SOFrameReport StaticOptimizationTrial::solveFrame(
    Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
    const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& qdd,
    const BodyForces* external, Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> force) {
    setState(model_, data, q, u);
    return frame(data, external, qdd, x, force);
}

SOFrameReport StaticOptimizationTrial::frame(Data& data, const BodyForces* external,
                                             const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                             Eigen::Ref<Eigen::VectorXd> x,
                                             Eigen::Ref<Eigen::VectorXd> force) {
    computeInverseDynamics(model_, data, qdd, external);
    tau_ = data.tau;
    return solveForTau(data, x, force);
}

void StaticOptimizationTrial::linearizeAt(const Eigen::Ref<const Eigen::VectorXd>& a) {
    if (!known_ && a.size() != 0)
        fail("static optimization: linearizing at activations needs the known (forward) muscles");
    if (a.size() != 0 && a.size() != nm_)
        fail("static optimization: ", nm_, " linearization activations expected (or none); got ",
             a.size());
    linearized_ = a.size() != 0;
    if (linearized_) linearAt_ = a;
}

SOFrameReport StaticOptimizationTrial::solveTorque(Data& data,
                                                   const Eigen::Ref<const Eigen::VectorXd>& tau,
                                                   Eigen::Ref<Eigen::VectorXd> x,
                                                   Eigen::Ref<Eigen::VectorXd> force) {
    checkSize("tau", tau.size(), nu_);
    tau_ = tau;
    return solveForTau(data, x, force);
}

SOFrameReport StaticOptimizationTrial::solveForTau(Data& data, Eigen::Ref<Eigen::VectorXd> x,
                                                   Eigen::Ref<Eigen::VectorXd> force) {
    const int n = nm_ + na_;
    checkSize("x", x.size(), n);
    checkSize("force", force.size(), n);
    const Eigen::VectorXd& u = data.u;
    if (physiology_) {
        paths_.computeLengthsAndMomentArms(model_, data, lengths_, R_);
        // v = dl/dt = -R u (R = -dl/du); the path geometry is not walked again.
        if (model_.nq() == nu_)
            speeds_.noalias() = -R_ * u;
        else
            paths_.computeSpeeds(model_, data, speeds_);
        for (int j = 0; j < nm_; ++j) {
            lm_[j] = lengths_[rows_[j]];
            vm_[j] = speeds_[rows_[j]];
        }
        // Linearized forward forces replace physiology's force per unit activation.
        if (!linearized_) physiology_->calc(lm_, vm_, fopt_);
        if (known_) {
            tauKnown_.setZero();
            for (int j = 0; j < nm_; ++j) {
                if (linearized_) {
                    // The forward muscle's tangent at the given activation a_r (Newton's
                    // linearization): F(a) ~ F(a_r) + F'(a_r) (a - a_r), written as the force at
                    // a_min plus F'(a_r) per unit activation above it.
                    const double amin = known_->spec(j).minimumActivation;
                    const double ar = std::clamp(linearAt_[j], amin, 1.0);
                    const double ad = std::clamp(ar, amin + kSlopeStep, 1.0 - kSlopeStep);
                    auto force = [&](double a) {
                        return known_->state(j, a, lm_[j], vm_[j], 0.0).tendonForce;
                    };
                    fopt_[j] = (force(ad + kSlopeStep) - force(ad - kSlopeStep)) / (2 * kSlopeStep);
                    known0_[j] = force(ar) - fopt_[j] * (ar - amin);
                } else {
                    // At activation 0 the model clamps to its minimum activation.
                    known0_[j] = known_->state(j, 0.0, lm_[j], vm_[j], 0.0).tendonForce;
                }
                tauKnown_ += R_.row(rows_[j]).transpose() * known0_[j];
            }
        }
    } else {
        paths_.computeMomentArms(model_, data, R_);
    }
    for (int j = 0; j < nm_; ++j) A_.col(j) = R_.row(rows_[j]).transpose() * fopt_[j];
    for (int k = 0; k < na_; ++k) {
        const SOActuatorSpec& a = actuators_[k];
        auto col = A_.col(nm_ + k);
        if (a.kind == SOActuatorSpec::Kind::Coordinate) {
            col.setZero();
            col[a.coordinate] = a.optimalForce;
            continue;
        }
        // J^T of the actuator's spatial force (ground Plücker) along its bodies' chains only.
        Eigen::VectorXd& g = data.generalizedForces;
        g.setZero();
        const Eigen::Isometry3d X = calcBodyTransform(model_, data, a.body);
        const Eigen::Vector3d force =
            a.optimalForce *
            (a.forceIsGlobal ? a.direction : Eigen::Vector3d(X.linear() * a.direction));
        if (a.kind == SOActuatorSpec::Kind::Point) {
            const Eigen::Vector3d p = a.pointIsGlobal ? a.point : Eigen::Vector3d(X * a.point);
            addBodyWrenchGeneralizedForces(model_, data, a.body, calcPluckerForce(p, force), g);
        } else {
            Vector6d w = Vector6d::Zero();
            w.head<3>() = force;  // a pure torque: the same moment about every point
            addBodyWrenchGeneralizedForces(model_, data, a.body, w, g);
            if (a.bodyB > 0) addBodyWrenchGeneralizedForces(model_, data, a.bodyB, -w, g);
        }
        col = g;
    }
    SOFrameReport rep;
    rhs_ = tau_ - tauKnown_;
    const BoundedQPResult res = qp_.solve(A_, rhs_, w_, lo_, hi_, x);
    rep.status = res.status;
    rep.iterations = res.iterations;
    rep.torqueResidual = res.equalityResidual;  // max |A x - tau| at this x, as the QP left it
    // KKT of min 1/2 |x|^2: mu = A^T lambda - x is 0 on the free set, <= 0 at a lower bound,
    // >= 0 at an upper bound.
    mu_ = qp_.dualProduct() - x;  // A^T lambda, as the QP left it with lambda
    double kkt = 0.0;
    constexpr double tol = 1e-9;
    for (int i = 0; i < n; ++i) {
        const bool atLo = x[i] <= lo_[i] + tol, atHi = x[i] >= hi_[i] - tol;
        if (atLo && atHi) continue;
        kkt = std::max(kkt, atLo   ? std::max(mu_[i], 0.0)
                            : atHi ? std::max(-mu_[i], 0.0)
                                   : std::abs(mu_[i]));
    }
    rep.kktError = kkt;
    force.head(nm_) = x.head(nm_).cwiseProduct(fopt_);
    for (int k = 0; k < na_; ++k) force[nm_ + k] = x[nm_ + k] * actuators_[k].optimalForce;
    return rep;
}

}  // namespace neuromech
