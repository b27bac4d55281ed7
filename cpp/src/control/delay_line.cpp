#include "neuromech/control/delay_line.hpp"

#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

DelayLine::DelayLine(int size, int delaySamples, const Eigen::VectorXd& initial)
    : delay_(delaySamples) {
    if (size <= 0) fail("DelayLine: size must be > 0, got ", size);
    if (delaySamples < 0) fail("DelayLine: the delay must be >= 0 samples, got ", delaySamples);
    buffer_.resize(size, delaySamples + 1);
    out_.resize(size);
    reset(initial);
}

DelayLine DelayLine::fromDuration(int size, double delay, double rate,
                                  const Eigen::VectorXd& initial) {
    if (!(rate > 0) || !std::isfinite(rate))
        fail("DelayLine: the control rate must be > 0 Hz, got ", rate);
    if (!(delay >= 0) || !std::isfinite(delay))
        fail("DelayLine: the delay must be >= 0 s, got ", delay);
    const double samples = delay * rate;
    const double n = std::round(samples);
    if (std::abs(samples - n) > 1e-9 * std::max(1.0, samples))
        fail("DelayLine: a delay of ", delay, " s is ", samples, " periods at ", rate,
             " Hz; it must be a whole number of control periods");
    return DelayLine(size, static_cast<int>(n), initial);
}

void DelayLine::reset(const Eigen::VectorXd& initial) {
    if (initial.size() != 0) checkSize("DelayLine initial value", initial.size(), buffer_.rows());
    for (int j = 0; j < buffer_.cols(); ++j)
        buffer_.col(j) = initial.size() ? initial : Eigen::VectorXd::Zero(buffer_.rows());
    head_ = 0;
}

const Eigen::VectorXd& DelayLine::push(const Eigen::Ref<const Eigen::VectorXd>& x) {
    checkSize("DelayLine input", x.size(), buffer_.rows());
    // Column head_ holds the sample from N periods ago (or the initial value); replace it.
    buffer_.col(head_) = x;
    head_ = (head_ + 1) % static_cast<int>(buffer_.cols());
    out_ = buffer_.col(head_);
    return out_;
}

}  // namespace neuromech
