#pragma once
/// @file delay_line.hpp
/// A fixed transport delay of a vector signal sampled at the control rate: what goes in at
/// control period k comes out at period k + N, exactly (a ring buffer, allocation-free).
/// E.g. the 60 ms sensorimotor delay of the balance controller: N = 60 at 1 kHz, 12 at 200 Hz.
#include <Eigen/Core>

namespace neuromech {

/// Delays a signal of fixed size by exactly N samples.
class DelayLine {
  public:
    /// size: signal length (> 0); delaySamples N >= 0; until N samples have gone in, the
    /// output is `initial` (zeros if empty).
    DelayLine(int size, int delaySamples, const Eigen::VectorXd& initial = Eigen::VectorXd());
    /// A delay of `delay` seconds at `rate` Hz; throws std::invalid_argument unless
    /// delay * rate is a whole number of samples (within 1e-9) and rate > 0, delay >= 0.
    static DelayLine fromDuration(int size, double delay, double rate,
                                  const Eigen::VectorXd& initial = Eigen::VectorXd());
    /// Puts in the sample of this period and returns the one put in N periods before.
    const Eigen::VectorXd& push(const Eigen::Ref<const Eigen::VectorXd>& x);
    /// Back to the initial output.
    void reset(const Eigen::VectorXd& initial = Eigen::VectorXd());
    int delaySamples() const { return delay_; }
    int size() const { return static_cast<int>(out_.size()); }

  private:
    int delay_ = 0, head_ = 0;
    Eigen::MatrixXd buffer_;  // size x (N + 1): column head_ is the oldest
    Eigen::VectorXd out_;
};

}  // namespace neuromech
