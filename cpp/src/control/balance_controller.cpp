#include "neuromech/control/balance_controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "neuromech/core/error.hpp"
#include "neuromech/multibody/kinematics.hpp"

namespace neuromech {

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

void checkBody(const Model& model, int body, const char* what) {
    if (body < 1 || body >= model.numBodies())
        failIndex("BalanceController: ", what, " body index ", body, " is outside [1, ",
                  model.numBodies(), ")");
}

}  // namespace

BalanceController::BalanceController(ModelPtr model, BalanceControllerSettings settings,
                                     std::shared_ptr<TorqueAllocation> allocation)
    : model_(std::move(model)),
      s_(std::move(settings)),
      allocation_(std::move(allocation)),
      delay_(DelayLine::fromDuration(9, s_.delay, s_.controlRate)) {
    if (!model_) fail("BalanceController: null model");
    const Model& m = *model_;
    ownData_ = std::make_unique<Data>(m);
    checkBody(m, s_.swingBody, "swing-foot");
    checkBody(m, s_.torsoBody, "torso");
    if (s_.supportPoints.empty()) fail("BalanceController: no support points");
    if (!s_.surrogate.allFinite() || !s_.comReference.allFinite())
        fail("BalanceController: surrogate coefficients and CoM reference must be finite");
    checkPidGains(s_.gains);
    if (!(s_.torqueLimit > 0)) fail("BalanceController: torqueLimit must be > 0");
    if (!(s_.capturePointGain >= 0) || !std::isfinite(s_.capturePointGain) ||
        !(s_.capturePointCopMargin >= 0) || !std::isfinite(s_.capturePointCopMargin) ||
        !(s_.capturePointToeMargin >= 0) || !std::isfinite(s_.capturePointToeMargin) ||
        !(s_.capturePointLateralMargin >= 0) || !std::isfinite(s_.capturePointLateralMargin))
        fail(
            "BalanceController: capturePointGain, capturePointCopMargin, capturePointToeMargin and "
            "capturePointLateralMargin must be finite and >= 0, got ",
            s_.capturePointGain, ", ", s_.capturePointCopMargin, ", ", s_.capturePointToeMargin,
            " and ", s_.capturePointLateralMargin);
    if (!(s_.comFollowTime >= 0) || !std::isfinite(s_.comFollowTime))
        fail("BalanceController: comFollowTime must be finite and >= 0 s, got ", s_.comFollowTime);
    checkPriorityOrder(s_.priority, 3);
    if (s_.unactuated.empty()) s_.unactuated = floatingBaseDofs(m);
    com_ = std::make_unique<ComTask>(m);
    swing_ = std::make_unique<StationTask>(m, s_.swingBody, s_.swingStation);
    torso_ = std::make_unique<StationTask>(m, s_.torsoBody, s_.torsoStation);
    tasks_ = {com_.get(), swing_.get(), torso_.get()};
    std::vector<int> dims = {3, 3, 3};
    if (s_.postureReference.size() > 0) {
        checkSize("BalanceController postureReference", s_.postureReference.size(), m.nq());
        if (m.nq() != m.nu()) fail("BalanceController: posture task needs nq == nu");
        if (!(s_.postureKp >= 0) || !(s_.postureKd >= 0))
            fail("BalanceController: posture gains must be >= 0");
        std::vector<int> coords;
        for (int i = 0; i < m.nu(); ++i)
            if (std::find(s_.unactuated.begin(), s_.unactuated.end(), i) == s_.unactuated.end())
                coords.push_back(i);
        posture_ = std::make_unique<PostureTask>(m, coords);
        tasks_.push_back(posture_.get());
        dims.push_back(static_cast<int>(coords.size()));
        postureRef_.resize(coords.size());
        for (size_t k = 0; k < coords.size(); ++k) postureRef_[k] = s_.postureReference[coords[k]];
    }
    osc_ = std::make_unique<SupportConsistentControl>(m, s_.supportPoints, dims, s_.unactuated);
    osc_->setSupportDamping(s_.supportDamping);
    for (int d : dims) xdd_.push_back(Eigen::VectorXd::Zero(d));
    order_.resize(dims.size());
    if (s_.supportLimits) {
        if (s_.supportLimitWeights.size() != 4)
            fail(
                "BalanceController: supportLimitWeights needs 4 weights (the priority ranks "
                "highest first, then the posture task), got ",
                s_.supportLimitWeights.size());
        SupportWrenchLimitSettings ls;
        ls.friction = s_.supportFriction;
        ls.minLoad = s_.supportMinLoad;
        ls.taskWeights.assign(dims.size(), 0.0);
        limits_ =
            std::make_unique<SupportWrenchLimits>(m, static_cast<int>(s_.supportPoints.size()),
                                                  static_cast<int>(dims.size()), s_.unactuated, ls);
    }
    setPriorityOrder(s_.priority);
    const double dt = 1.0 / s_.controlRate;
    for (int t = 0; t < 3; ++t) pids_.emplace_back(3, dt, s_.gains);
    ref_ = refRate_ = pos_ = vel_ = cmd_ = applied_ = Eigen::VectorXd::Zero(9);
    tauDesired_ = Eigen::VectorXd::Zero(m.nu());
    supportPos_.assign(s_.supportPoints.size(), Eigen::Vector3d::Zero());
    if (allocation_) allocation_->initialize(m);
}

void BalanceController::initialize(const Model& model) {
    if (&model != model_.get() && (model.nq() != model_->nq() || model.nu() != model_->nu() ||
                                   model.numBodies() != model_->numBodies()))
        fail("BalanceController: built for a model with nq = ", model_->nq(),
             ", nu = ", model_->nu(), " and ", model_->numBodies(),
             " bodies; the simulated one has nq = ", model.nq(), ", nu = ", model.nu(), " and ",
             model.numBodies());
    reset();
    // Its static optimization starts again too (the activation estimate of an activation lead).
    if (allocation_) allocation_->initialize(*model_);
}

void BalanceController::setPriorityOrder(const std::vector<int>& order) {
    checkPriorityOrder(order, 3);
    for (int k = 0; k < 3; ++k) order_[k] = order[k];
    if (order_.size() == 4) order_[3] = 3;
    s_.priority.assign(order.begin(), order.end());
    osc_->setPriorityOrder(order_);
    // The limits weigh each task by its priority rank.
    if (limits_)
        for (size_t r = 0; r < order_.size(); ++r)
            limits_->setTaskWeight(order_[r], s_.supportLimitWeights[r]);
}

void BalanceController::reset() {
    for (Pid& p : pids_) p.reset();
    delay_.reset();
    haveCentroid_ = false;
    follow_.setZero();
    followRate_.setZero();
    times_ = BalanceStageTimes();
}

std::vector<std::string> BalanceController::signalNames() const {
    std::vector<std::string> names;
    for (const char* kind : {"task", "ref", "acc"})
        for (const char* t : {"com", "swing_foot", "torso"})
            for (const char* a : {"x", "y", "z"})
                names.push_back(std::string(kind) + "_" + t + "_" + a);
    for (const char* n : {"cop_demand_x", "cop_demand_z", "cop_margin", "support_limited"})
        names.push_back(n);
    return names;
}

void BalanceController::signals(Eigen::Ref<Eigen::VectorXd> out) const {
    out.segment<9>(0) = pos_;
    out.segment<9>(9) = ref_;
    out.segment<9>(18) = applied_;
    out.segment<2>(27) = copDemand_;
    out[29] = copMargin_;
    out[30] = supportLimited() ? 1.0 : 0.0;
}

void BalanceController::computeCopDemand() {
    // Vertical-force weighted positions of the support points (ground y up), and the distance of
    // that CoP inside the points' (x, z) bounding box.
    const Eigen::VectorXd& f = limits_ ? limits_->contactForces() : osc_->contactForces();
    double fy = 0, px = 0, pz = 0;
    for (size_t k = 0; k < supportPos_.size(); ++k) {
        const Eigen::Vector3d& x = supportPos_[k];
        const double fk = f[3 * static_cast<int>(k) + 1];
        fy += fk;
        px += fk * x[0];
        pz += fk * x[2];
    }
    if (!(fy > 0)) {
        copDemand_.setConstant(std::numeric_limits<double>::quiet_NaN());
        copMargin_ = -std::numeric_limits<double>::infinity();
        return;
    }
    copDemand_ << px / fy, pz / fy;
    const Eigen::Vector3d &lo = supportLo_, &hi = supportHi_;
    copMargin_ = std::min({copDemand_[0] - lo[0], hi[0] - copDemand_[0], copDemand_[1] - lo[2],
                           hi[2] - copDemand_[1]});
}

void BalanceController::computeSupport(const Model& m, const Data& data) {
    const bool velocity = s_.comFollowsSupport || s_.capturePointGain > 0;
    supportCentroid_.setZero();
    supportVelocity_.setZero();
    supportLo_.setConstant(1e300);
    supportHi_.setConstant(-1e300);
    for (size_t k = 0; k < supportPos_.size(); ++k) {
        const ContactPoint& p = s_.supportPoints[k];
        const Eigen::Vector3d& x = supportPos_[k] = calcStationPosition(m, data, p.body, p.station);
        supportCentroid_ += x;
        if (velocity) supportVelocity_ += calcStationVelocity(m, data, p.body, p.station);
        supportLo_ = supportLo_.cwiseMin(x);
        supportHi_ = supportHi_.cwiseMax(x);
    }
    const double n = static_cast<double>(supportPos_.size());
    supportCentroid_ /= n;
    supportVelocity_ /= n;
}

void BalanceController::applyCapturePointLaw(const Model& m) {
    // Capture-point law for the horizontal CoM (Englsberger et al. 2011), predicted over the
    // delay: the CoM with the acceleration now being applied, the support at its velocity.
    const double tau = s_.delay;
    const Eigen::Vector3d lo = supportLo_ + tau * supportVelocity_,
                          hi = supportHi_ + tau * supportVelocity_;
    const double h = pos_[1] - supportCentroid_[1], g = m.gravity().norm();
    if (!(h > 0) || !(g > 0)) return;  // CoM at or below the support: leave the PID's
    const double w = std::sqrt(g / h), k = s_.capturePointGain;
    for (int a : {0, 2}) {
        if (a == 2 && !s_.capturePointLateral) continue;
        const double x = pos_[a] + tau * vel_[a] + 0.5 * tau * tau * applied_[a];
        const double v = vel_[a] + tau * applied_[a];
        const double r = ref_[a] + tau * refRate_[a];
        const double xi = x + v / w;
        double p = xi - (refRate_[a] + k * (r - xi)) / w;
        // Heel (-x) and toe (+x) margins along x; the lateral margin on both sides along z.
        const double pl =
                         lo[a] + (a == 0 ? s_.capturePointCopMargin : s_.capturePointLateralMargin),
                     ph =
                         hi[a] - (a == 0 ? s_.capturePointToeMargin : s_.capturePointLateralMargin);
        p = pl <= ph ? std::clamp(p, pl, ph) : 0.5 * (lo[a] + hi[a]);
        cmd_[a] = w * w * (x - p);
    }
}

Eigen::Matrix<double, 6, 1> BalanceController::evaluateSurrogate(double X, double Y) const {
    Eigen::Matrix<double, 6, 1> phi;
    phi << 1.0, X, Y, X * X, X * Y, Y * Y;
    return s_.surrogate * phi;
}

void BalanceController::compute(const ControllerInput& in, ControllerOutput& out) {
    // The controller's own model; its kinematics at the plant's state unless the plant is it.
    const Model& m = *model_;
    const bool own = in.model != model_.get();
    Data& data = own ? *ownData_ : *in.data;
    if (own) setState(m, data, *in.q, *in.u);
    ControllerInput input = in;
    input.model = &m;
    input.data = &data;
    const auto t0 = Clock::now();
    // (a) task positions and references.
    for (int t = 0; t < 3; ++t) {
        tasks_[t]->update(m, data);
        pos_.segment<3>(3 * t) = tasks_[t]->position();
        vel_.segment<3>(3 * t) = tasks_[t]->velocity();
    }
    computeSupport(m, data);
    ref_.head<3>() = s_.comReference;
    refRate_.setZero();
    if (s_.comFollowsSupport) {
        const Eigen::Vector3d &c = supportCentroid_, &cd = supportVelocity_;
        if (!haveCentroid_) {
            centroid0_ = c;
            haveCentroid_ = true;
        }
        const Eigen::Vector2d disp(c[0] - centroid0_[0], c[2] - centroid0_[2]);
        if (s_.comFollowTime > 0) {
            // Critically damped follower f'' = w^2 (d - f) - 2 w f' (semi-implicit Euler, 1 tick).
            const double w = 1.0 / s_.comFollowTime, dt = 1.0 / s_.controlRate;
            followRate_ += dt * (w * w * (disp - follow_) - 2.0 * w * followRate_);
            follow_ += dt * followRate_;
        } else {
            follow_ = disp;
            followRate_ << cd[0], cd[2];
        }
        ref_[0] += follow_[0];
        ref_[2] += follow_[1];
        refRate_[0] = followRate_[0];
        refRate_[2] = followRate_[1];
    }
    // Surrogate references and their rates by the chain rule through the CoM velocity.
    const double X = pos_[0], Y = pos_[2], Xd = vel_[0], Yd = vel_[2];
    ref_.tail<6>() = evaluateSurrogate(X, Y);
    const auto& b = s_.surrogate;
    refRate_.tail<6>() = (b.col(1) + 2.0 * X * b.col(3) + Y * b.col(4)) * Xd +
                         (b.col(2) + X * b.col(4) + 2.0 * Y * b.col(5)) * Yd;
    const auto t1 = Clock::now();
    // (b) PIDs, (c) the delay.
    for (int t = 0; t < 3; ++t)
        cmd_.segment<3>(3 * t) = pids_[t].step(ref_.segment<3>(3 * t), refRate_.segment<3>(3 * t),
                                               pos_.segment<3>(3 * t), vel_.segment<3>(3 * t));
    if (s_.capturePointGain > 0) applyCapturePointLaw(m);
    applied_ = delay_.push(cmd_);
    for (int t = 0; t < 3; ++t) xdd_[t] = applied_.segment<3>(3 * t);
    if (posture_) {
        posture_->update(m, data);
        xdd_[3].array() = s_.postureKp * (postureRef_ - posture_->position()).array() -
                          s_.postureKd * posture_->velocity().array();
    }
    const auto t2 = Clock::now();
    // (d) support-consistent prioritized operational-space torques.
    osc_->compute(m, data, tasks_, xdd_);
    if (limits_) {
        limits_->compute(m, data, *osc_, tasks_);
        tauDesired_ = limits_->torque();
    } else {
        tauDesired_ = osc_->torque();
    }
    computeCopDemand();
    const double lim = s_.torqueLimit;
    tauDesired_ = tauDesired_.cwiseMax(-lim).cwiseMin(lim);
    const auto t3 = Clock::now();
    // (e) allocation to the actuators.
    if (allocation_)
        allocation_->allocate(input, tauDesired_, out);
    else
        out.tau = tauDesired_;
    const auto t4 = Clock::now();
    times_.references += seconds(t0, t1);
    times_.pid += seconds(t1, t2);
    times_.operationalSpace += seconds(t2, t3);
    times_.allocation += seconds(t3, t4);
    ++times_.calls;
}

}  // namespace neuromech
