#pragma once
/// @file kinematics.hpp
/// Pose, velocity, body transforms, stations, markers, mass center and their Jacobians.
/// All positions in ground [m]; Jacobians map generalized speeds u to ground-frame velocities.
/// setPosition/setState run neuromech's forward kinematics on the Model's RigidBodyTree
/// (rigid_body_tree.hpp) into data.tree; every function below reads it (no Simbody realize).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "neuromech/multibody/data.hpp"

namespace neuromech {

using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

/// Sets q (size nq) and computes the position kinematics (body transforms, motion subspaces);
/// velocities are then unset until setState. Throws std::invalid_argument on wrong size or NaN.
void setPosition(const Model& model, Data& data, VectorRef q);
/// Sets q and u (sizes nq, nu) and computes positions, velocities and bias accelerations.
void setState(const Model& model, Data& data, VectorRef q, VectorRef u);

/// Transform of body `body`'s frame in ground (4x4 homogeneous) at the pose in data.
Eigen::Isometry3d calcBodyTransform(const Model& model, const Data& data, int body);
/// Position in ground of a point fixed at `station` (body frame) on `body`.
Eigen::Vector3d calcStationPosition(const Model& model, const Data& data, int body,
                                    const Eigen::Vector3d& station);
/// Velocity in ground of a body-fixed point [m/s] (needs setState; throws otherwise).
Eigen::Vector3d calcStationVelocity(const Model& model, const Data& data, int body,
                                    const Eigen::Vector3d& station);
/// Station Jacobian J [3 x nu] so that v = J u; written into `J` (resized only if needed).
void calcStationJacobian(const Model& model, Data& data, int body, const Eigen::Vector3d& station,
                         Eigen::MatrixXd& J);
/// Jdot*u of a station [m/s^2]: its acceleration when udot = 0 (needs setState; throws otherwise).
Eigen::Vector3d calcStationJdotU(const Model& model, const Data& data, int body,
                                 const Eigen::Vector3d& station);
/// Frame (spatial) Jacobian [6 x nu], rows (angular; linear) of the body frame's origin.
void calcFrameJacobian(const Model& model, Data& data, int body, Eigen::MatrixXd& J);

/// Fills data.markers [nm x 3] with all marker positions in ground.
void computeMarkerPositions(const Model& model, Data& data);
/// Fills data.com and data.comJacobian; with velocities set, also comVelocity and comJdotU.
void computeCenterOfMass(const Model& model, Data& data, bool withVelocity = false);

}  // namespace neuromech
