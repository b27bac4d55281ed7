#pragma once
/// @file coordinate_forces.hpp
/// Passive generalized forces on single coordinates, as OpenSim's CoordinateLimitForce,
/// SpringGeneralizedForce and ExpressionBasedCoordinateForce define them (Delp et al. 2007, IEEE
/// TBME 54:1940, OpenSim; the limit force's smooth stiffness onset is Simbody's quintic step). Pure
/// functions of one coordinate's value q and speed qdot, in SI units and radians (the .osim file's
/// degrees are converted when it is read). A Model keeps the ones its file lists; the dynamics
/// kernels (dynamics.hpp) apply them with gravity, so inverse and forward dynamics, and everything
/// built on them, include them.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "neuromech/core/expression.hpp"
#include "neuromech/multibody/model_spec.hpp"

namespace neuromech {

/// OpenSim CoordinateLimitForce: a spring-damper that engages smoothly beyond a coordinate's
/// limits. Units: q in rad (rotational) or m; stiffness per unit of q (N m/rad or N/m); damping
/// N m s/rad or N s/m. The .osim file gives limits and transition in degrees and stiffness and
/// damping per degree for rotational coordinates.
struct CoordinateLimitForceParams {
    std::string name;
    int coordinate = -1;          ///< coordinate (q and u) index in the model
    double upperStiffness = 0.0;  ///< K_up > 0 [N m/rad or N/m]
    double upperLimit = 0.0;      ///< q_up [rad or m]
    double lowerStiffness = 0.0;  ///< K_low > 0 [N m/rad or N/m]
    double lowerLimit = 0.0;      ///< q_low <= q_up [rad or m]
    double damping = 0.0;         ///< c >= 0 [N m s/rad or N s/m]
    double transition = 0.0;      ///< width of the stiffness onset, > 0 [rad or m]
    int line = 0;                 ///< source line in the .osim file (0 if built in code)
};

/// OpenSim SpringGeneralizedForce: F = -stiffness (q - restLength) - viscosity qdot, in the
/// coordinate's own units (the file's values are used as they are, as OpenSim does).
struct SpringGeneralizedForceParams {
    std::string name;
    int coordinate = -1;      ///< coordinate (q and u) index in the model
    double stiffness = 0.0;   ///< [N m/rad or N/m]
    double restLength = 0.0;  ///< [rad or m]
    double viscosity = 0.0;   ///< [N m s/rad or N s/m]
    int line = 0;
};

/// OpenSim ExpressionBasedCoordinateForce: F = f(q, qdot), an expression of the coordinate's value
/// and speed in the model's units (rad or m; rad/s or m/s), giving N m or N.
struct ExpressionCoordinateForceParams {
    std::string name;
    int coordinate = -1;  ///< coordinate (q and u) index in the model
    Expression expression{"0", {"q", "qdot"}};
    int line = 0;
};

/// The passive coordinate forces of a model.
struct CoordinateForces {
    std::vector<CoordinateLimitForceParams> limits;
    std::vector<SpringGeneralizedForceParams> springs;
    std::vector<ExpressionCoordinateForceParams> expressions;
    bool empty() const { return limits.empty() && springs.empty() && expressions.empty(); }
    /// Number of elements (limits, then springs, then expressions: the order of elementNames()).
    int size() const {
        return static_cast<int>(limits.size() + springs.size() + expressions.size());
    }
    std::vector<std::string> elementNames() const;
};

/// Simbody's quintic step (SimTK::stepUp): 0 for x <= 0, 1 for x >= 1, 10x^3 - 15x^4 + 6x^5
/// between (value, slope and curvature continuous).
double calcQuinticStep(double x);

/// The generalized force [N m or N] of a CoordinateLimitForce at coordinate value q and speed
/// qdot: -K_up s_up (q - q_up) + K_low s_low (q_low - q) - c (s_up + s_low) qdot, where
/// s_up = step((q - q_up) / transition) and s_low = step((q_low - q) / transition).
double calcCoordinateLimitForce(const CoordinateLimitForceParams& p, double q, double qdot);

/// The generalized force [N m or N] of a SpringGeneralizedForce at q and qdot.
double calcSpringGeneralizedForce(const SpringGeneralizedForceParams& p, double q, double qdot);

/// The generalized force [N m or N] of an ExpressionBasedCoordinateForce at q and qdot.
double calcExpressionCoordinateForce(const ExpressionCoordinateForceParams& p, double q,
                                     double qdot);

/// Whether `element` (a ForceSet entry) is a CoordinateLimitForce, SpringGeneralizedForce or
/// ExpressionBasedCoordinateForce.
bool isCoordinateForce(const RawElementSpec& element);
/// The coordinate named by a coordinate force element's <coordinate> ("" if it names none).
std::string coordinateForceCoordinate(const RawElementSpec& element);

/// The CoordinateLimitForce, SpringGeneralizedForce and ExpressionBasedCoordinateForce entries of
/// spec.forces (those with
/// appliesForce false or isDisabled true left out), with their coordinates looked up in
/// `coordinateNames` (q order) and converted to SI by `rotational`. Throws std::invalid_argument
/// naming the file, line and element for an unknown coordinate, a property that is not a number,
/// a bad value (stiffness <= 0, transition <= 0, damping < 0, lower limit above upper limit) or
/// an expression that does not parse (its variables are q and qdot).
CoordinateForces readCoordinateForces(const ModelSpec& spec,
                                      const std::vector<std::string>& coordinateNames,
                                      const std::vector<bool>& rotational);

/// out += the generalized forces [nu] of every element at q [nq], u [nu] (nq == nu), or only of
/// the elements whose flag in `mask` (size forces.size(), elementNames() order) is true.
void addCoordinateForces(const CoordinateForces& forces, const Eigen::Ref<const Eigen::VectorXd>& q,
                         const Eigen::Ref<const Eigen::VectorXd>& u,
                         Eigen::Ref<Eigen::VectorXd> out, const std::vector<bool>* mask = nullptr);

/// dFdq += dF/dq and dFdu += dF/du [nu x nu] of every element at q, u (each on its own diagonal
/// entry), by central differences (step 1e-6 (1 + |x|)); for the linearly implicit integrator.
/// Allocation-free.
void addCoordinateForceJacobian(const CoordinateForces& forces,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& u,
                                Eigen::Ref<Eigen::MatrixXd> dFdq, Eigen::Ref<Eigen::MatrixXd> dFdu);

}  // namespace neuromech
