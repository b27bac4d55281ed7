#include "neuromech/control/pid.hpp"

#include <cassert>
#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

void checkPidGains(const PidGains& g) {
    for (double v : {g.kp, g.ki, g.kd})
        if (!std::isfinite(v) || v < 0)
            fail("PID gains must be finite and >= 0; got kp = ", g.kp, ", ki = ", g.ki,
                 ", kd = ", g.kd);
    if (!(g.integralLimit > 0)) fail("PID integralLimit must be > 0; got ", g.integralLimit);
}

Pid::Pid(int size, double dt, const PidGains& gains) : dt_(dt), gains_(gains) {
    if (size <= 0) fail("Pid: size must be > 0; got ", size);
    if (!(dt > 0) || !std::isfinite(dt)) fail("Pid: sample period must be > 0; got ", dt);
    checkPidGains(gains);
    integral_ = Eigen::VectorXd::Zero(size);
    out_ = Eigen::VectorXd::Zero(size);
}

const Eigen::VectorXd& Pid::step(const Eigen::Ref<const Eigen::VectorXd>& r,
                                 const Eigen::Ref<const Eigen::VectorXd>& rdot,
                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& xdot) {
    assert(r.size() == out_.size() && rdot.size() == out_.size() && x.size() == out_.size() &&
           xdot.size() == out_.size());
    const double lim = gains_.integralLimit;
    for (int i = 0; i < out_.size(); ++i) {
        const double e = r[i] - x[i];
        out_[i] = gains_.kp * e + gains_.ki * integral_[i] + gains_.kd * (rdot[i] - xdot[i]);
        integral_[i] = std::fmax(-lim, std::fmin(lim, integral_[i] + e * dt_));
    }
    return out_;
}

void Pid::reset() { integral_.setZero(); }

}  // namespace neuromech
