#pragma once
/// @file operational_space.hpp
/// Operational-space quantities of one task (Khatib 1987, "A unified approach for motion and force
/// control of robot manipulators: the operational space formulation", IEEE J. Robot. Autom. 3(1)):
/// with M qdd + b + g = Gamma and a task xdd = J qdd + Jdot u,
///   Lambda = (J M^-1 J^T)^-1        task-space inertia (pseudo- or damped inverse when singular)
///   Jbar   = M^-1 J^T Lambda        dynamically consistent generalized inverse of J
///   mu     = Lambda J M^-1 b - Lambda Jdot u,   p = Lambda J M^-1 g
///   N      = I - Jbar J             dynamically consistent null-space projector
///   F      = Lambda xdd* + mu + p,  Gamma = J^T F  gives J qdd + Jdot u = xdd*.
/// M^-1 products use the sparse L^T D L factors of M (rigid_body_tree.hpp); M^-1 is never formed.
#include <Eigen/Core>

#include "neuromech/control/psd_inverse.hpp"
#include "neuromech/control/task.hpp"
#include "neuromech/multibody/data.hpp"

namespace neuromech {

/// Fills data.M (CRBA), its L^T D L factors (data.tree.LD), data.bias = b(q, u) and
/// data.gravity = g(q) at the state in data (setState must have been called; throws otherwise).
/// The controllers below read these. Allocation-free.
void computeControlDynamics(const Model& model, Data& data);

/// X <- M^-1 X, column by column, with the factors left in data by computeControlDynamics.
/// X has nu rows. Allocation-free.
void solveMassMatrixColumns(const Model& model, const Data& data, Eigen::Ref<Eigen::MatrixXd> X);

/// Results and workspace of computeOperationalSpace for a task of dimension m on nu speeds.
struct OperationalSpaceData {
    /// Empty (for containers); use the sized constructor.
    OperationalSpaceData() = default;
    /// Buffers for a task of dimension m on `model`.
    OperationalSpaceData(const Model& model, int m);

    Eigen::MatrixXd lambda;       ///< task-space inertia Lambda [m x m] (kg, kg m^2, ... per task)
    Eigen::MatrixXd lambdaInv;    ///< J M^-1 J^T [m x m]
    Eigen::MatrixXd minvJt;       ///< M^-1 J^T [nu x m]
    Eigen::MatrixXd jbar;         ///< Jbar = M^-1 J^T Lambda [nu x m]
    Eigen::MatrixXd nullspace;    ///< N = I - Jbar J [nu x nu]
    Eigen::VectorXd mu;           ///< Coriolis/centrifugal task force [m]
    Eigen::VectorXd p;            ///< gravity task force [m]
    Eigen::VectorXd taskScratch;  ///< [m]
    int rank = 0;                 ///< numerical rank of J M^-1 J^T (m when non-singular)
    PsdInverse inverse;           ///< workspace of the (pseudo-)inverse
};

/// Fills `os` for a task with Jacobian J [m x nu] and bias acceleration jdotu [m] at the state of
/// `data`; needs computeControlDynamics at the same state. A singular J M^-1 J^T gets the
/// pseudo-inverse (or damped inverse, see PsdInverseOptions). Allocation-free.
void computeOperationalSpace(const Model& model, Data& data,
                             const Eigen::Ref<const Eigen::MatrixXd>& J,
                             const Eigen::Ref<const Eigen::VectorXd>& jdotu,
                             OperationalSpaceData& os, const PsdInverseOptions& options = {});
/// The same for a task, after task.update(model, data).
void computeOperationalSpace(const Model& model, Data& data, const Task& task,
                             OperationalSpaceData& os, const PsdInverseOptions& options = {});

/// F = Lambda xdd + mu + p [m]: the task force that produces the task acceleration xdd when
/// Gamma = J^T F is applied (in the units of the task's dual: N for positions, N m for angles).
void calcTaskForce(const OperationalSpaceData& os, const Eigen::Ref<const Eigen::VectorXd>& xdd,
                   Eigen::Ref<Eigen::VectorXd> F);

}  // namespace neuromech
