#pragma once
/// @file inverse_kinematics.hpp
/// Per-frame inverse kinematics: weighted least-squares fit of model markers to measured marker
/// positions plus coordinate tasks (OpenSim's InverseKinematicsTool objective,
/// sum_i w_i |p_i(q) - x_i|^2 + sum_j w_j (q_j - qref_j)^2), solved by Levenberg-Marquardt
/// (Marquardt 1963) with analytic station Jacobians, warm started from the previous frame.
#include <Eigen/Core>
#include <vector>

#include "neuromech/multibody/data.hpp"

namespace neuromech {

/// Solver controls.
struct InverseKinematicsSettings {
    double stepTolerance = 1e-12;  ///< stop when the largest |dq_j| is below this [rad or m]
    double costTolerance = 1e-15;  ///< ... or the cost decreases by less than this (relative)
    int maxIterations = 200;
    double initialDamping = 1e-6;  ///< Levenberg-Marquardt lambda, relative to diag(J^T J)
};

/// What one frame's solve did.
struct InverseKinematicsReport {
    int iterations = 0;
    bool converged = false;
    double cost = 0.0;            ///< objective at the solution [m^2 weighted]
    double rmsMarkerError = 0.0;  ///< over the markers present [m]
    double maxMarkerError = 0.0;  ///< [m]
    int maxErrorMarker = -1;      ///< task index of the worst marker
    int markersUsed = 0;
};

/// The fit of one marker set (tasks chosen once); solve() allocates nothing.
class InverseKinematicsSolver {
  public:
    /// markers: model marker indices with weights (> 0); coordinates: coordinate indices with
    /// weights (> 0) for coordinate tasks. Throws std::invalid_argument on bad indices/weights or
    /// when the model has joints whose speeds are not coordinate rates (Ball, Free).
    InverseKinematicsSolver(const Model& model, std::vector<int> markers,
                            std::vector<double> markerWeights, std::vector<int> coordinates,
                            std::vector<double> coordinateWeights,
                            InverseKinematicsSettings settings = {});
    /// Solves one frame. q: initial guess in, solution out [nq]. targets: [markers x 3] measured
    /// positions in ground [m] (NaN rows = missing marker, skipped). coordinateTargets: [tasks].
    InverseKinematicsReport solve(Data& data, Eigen::Ref<Eigen::VectorXd> q,
                                  const Eigen::Ref<const Eigen::MatrixXd>& targets,
                                  const Eigen::Ref<const Eigen::VectorXd>& coordinateTargets);
    /// Per-marker errors |p_i - x_i| of the last solve [m] (NaN where missing).
    const Eigen::VectorXd& markerErrors() const { return errors_; }

  private:
    const Model& model_;
    std::vector<int> markers_, coords_;
    Eigen::VectorXd wm_, wc_;
    InverseKinematicsSettings settings_;
    Eigen::MatrixXd J_, JtJ_, Ji_, A_;
    Eigen::VectorXd r_, Jtr_, dq_, qtry_, errors_;
    double evaluate(Data& data, const Eigen::VectorXd& q,
                    const Eigen::Ref<const Eigen::MatrixXd>& targets,
                    const Eigen::Ref<const Eigen::VectorXd>& coordTargets, bool withJacobian);
};

}  // namespace neuromech
