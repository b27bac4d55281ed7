#pragma once
/// @file frame_math.hpp
/// Small conversions between OpenSim frame descriptions, Eigen and Simbody types.
#include <SimTKcommon.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "neuromech/multibody/model_spec.hpp"

namespace neuromech {

/// Rotation from body-fixed X-Y-Z angles [rad] (OpenSim's `orientation`).
Eigen::Matrix3d rotationBodyFixedXYZ(const Eigen::Vector3d& angles);
/// Body-fixed X-Y-Z angles [rad] of a rotation (inverse of rotationBodyFixedXYZ).
Eigen::Vector3d bodyFixedXYZFromRotation(const Eigen::Matrix3d& R);
/// The transform of a frame in its body: X_BF.
Eigen::Isometry3d frameTransform(const FrameSpec& frame);
/// Symmetric inertia matrix from (Ixx, Iyy, Izz, Ixy, Ixz, Iyz).
Eigen::Matrix3d inertiaMatrix(const Eigen::Matrix<double, 6, 1>& inertia);

/// Eigen <-> Simbody.
SimTK::Transform toSimTK(const Eigen::Isometry3d& X);
Eigen::Isometry3d fromSimTK(const SimTK::Transform& X);
inline SimTK::Vec3 toSimTK(const Eigen::Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d fromSimTK(const SimTK::Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace neuromech
