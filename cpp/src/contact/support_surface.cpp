#include "neuromech/contact/support_surface.hpp"

#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

SupportSurface::SupportSurface(const TrapezoidalTranslation& m) : motion_(m) {
    if (!std::isfinite(m.distance) || m.distance < 0)
        fail("support surface: distance must be finite and >= 0, got ", m.distance, " m");
    if (!std::isfinite(m.peakSpeed) || !(m.peakSpeed > 0))
        fail("support surface: peak speed must be > 0, got ", m.peakSpeed, " m/s");
    if (!std::isfinite(m.acceleration) || !(m.acceleration > 0))
        fail("support surface: acceleration must be > 0, got ", m.acceleration, " m/s^2");
    if (!std::isfinite(m.onsetTime))
        fail("support surface: onset time must be finite, got ", m.onsetTime);
    const double len = m.direction.norm();
    if (!std::isfinite(len) || !(len > 0))
        fail("support surface: direction must be a non-zero vector, got (", m.direction.transpose(),
             ")");
    unit_ = m.direction / len;
    const double a = m.acceleration;
    // Trapezoid if the peak speed is reached, triangle otherwise.
    if (m.peakSpeed * m.peakSpeed / a <= m.distance) {
        speed_ = m.peakSpeed;
        accelTime_ = speed_ / a;
        cruiseTime_ = (m.distance - speed_ * speed_ / a) / speed_;
    } else {
        speed_ = std::sqrt(m.distance * a);
        accelTime_ = speed_ / a;
        cruiseTime_ = 0.0;
    }
}

SupportSurfaceKinematics SupportSurface::calcKinematics(double t) const {
    SupportSurfaceKinematics k;
    const double a = motion_.acceleration, ta = accelTime_, tc = cruiseTime_, V = speed_;
    const double tau = t - motion_.onsetTime;
    double s = 0, v = 0, acc = 0;
    if (motion_.distance == 0 || tau <= 0) {
        // still
    } else if (tau < ta) {
        acc = a;
        v = a * tau;
        s = 0.5 * a * tau * tau;
    } else if (tau < ta + tc) {
        v = V;
        s = 0.5 * V * ta + V * (tau - ta);
    } else if (tau < 2 * ta + tc) {
        const double r = 2 * ta + tc - tau;  // time left
        acc = -a;
        v = a * r;
        s = motion_.distance - 0.5 * a * r * r;
    } else {
        s = motion_.distance;
    }
    k.position = s * unit_;
    k.velocity = v * unit_;
    k.acceleration = acc * unit_;
    return k;
}

}  // namespace neuromech
