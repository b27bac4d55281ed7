#pragma once
/// @file support_surface.hpp
/// A support surface (force platform) that translates on a prescribed trajectory and carries
/// contact half-spaces: a trapezoidal velocity profile (constant acceleration, cruise at peak
/// speed, constant deceleration), as the CAREN platform perturbations (e.g. 6 cm at 40 cm/s).
#include <Eigen/Core>

namespace neuromech {

/// A point-to-point translation with a trapezoidal velocity profile. If the distance is too
/// short to reach the peak speed, the profile is triangular (peak sqrt(distance acceleration)).
struct TrapezoidalTranslation {
    double distance = 0.0;      ///< total displacement [m], >= 0 (0: the surface stays still)
    double peakSpeed = 0.4;     ///< [m/s], > 0
    double acceleration = 5.0;  ///< magnitude of the acceleration and deceleration [m/s^2], > 0
    Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< in ground, normalized on use
    double onsetTime = 0.0;                                ///< start of the motion [s]
};

/// Position, velocity and acceleration of a support surface at one time, in ground.
struct SupportSurfaceKinematics {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< displacement from the start [m]
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< [m/s]
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< [m/s^2]
};

/// A rigid support surface moving by pure translation along a TrapezoidalTranslation.
class SupportSurface {
  public:
    /// A surface that never moves.
    SupportSurface() = default;
    /// Throws std::invalid_argument on a negative distance, a non-positive speed or
    /// acceleration, a zero direction or non-finite values.
    explicit SupportSurface(const TrapezoidalTranslation& motion);
    /// Exact kinematics at time t [s].
    SupportSurfaceKinematics calcKinematics(double t) const;
    /// Time [s] at which the motion ends.
    double endTime() const { return motion_.onsetTime + 2 * accelTime_ + cruiseTime_; }
    /// Speed actually reached [m/s] (less than peakSpeed for a triangular profile).
    double reachedSpeed() const { return speed_; }
    const TrapezoidalTranslation& motion() const { return motion_; }

  private:
    TrapezoidalTranslation motion_;
    Eigen::Vector3d unit_ = Eigen::Vector3d::UnitX();
    double speed_ = 0.0, accelTime_ = 0.0, cruiseTime_ = 0.0;
};

}  // namespace neuromech
