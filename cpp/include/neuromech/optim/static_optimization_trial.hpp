#pragma once
/// @file static_optimization_trial.hpp
/// Static optimization of whole trials in C++ (Crowninshield & Brand 1981; OpenSim's
/// StaticOptimization with activation_exponent 2): per frame, inverse dynamics with external
/// loads gives tau; the paths' moment arms R(q) and each muscle's force per unit activation f
/// (maximum isometric force, or with muscle physiology OpenSim's rigid-tendon active force,
/// InextensibleTendonForce) and the reserve/residual actuators' generalized forces G(q) make
/// A = [R^T diag(f), G]; BoundedQP solves min 1/2 |x|^2, A x = tau, lo <= x <= hi exactly, warm
/// started from the previous frame. Sized once; solveFrame allocates nothing.
// Crowninshield RD, Brand RA (1981) J Biomech 14:793-801.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "neuromech/contact/external_loads.hpp"
#include "neuromech/multibody/data.hpp"
#include "neuromech/multibody/model.hpp"
#include "neuromech/muscle/geometry_path.hpp"
#include "neuromech/muscle/inextensible_tendon_force.hpp"
#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/optim/bounded_qp.hpp"

namespace neuromech {

/// A reserve or residual actuator (OpenSim CoordinateActuator, PointActuator, TorqueActuator):
/// its generalized force per unit control at pose q.
struct SOActuatorSpec {
    enum class Kind { Coordinate, Point, Torque };
    Kind kind = Kind::Coordinate;
    double optimalForce = 1.0;  ///< [N m], [N] or [N m] per unit control
    int coordinate = -1;        ///< Coordinate: u index
    int body = -1;              ///< Point: the body; Torque: body A (model body indices)
    int bodyB = -1;             ///< Torque: body B (-1 or 0 = ground: none)
    Eigen::Vector3d point = Eigen::Vector3d::Zero();      ///< Point: application point [m]
    Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< Point: force; Torque: axis
    bool pointIsGlobal = false;                           ///< point in ground (else in the body)
    bool forceIsGlobal = true;  ///< direction/axis in ground (else in the body / body A)
};

/// What one frame did.
struct SOFrameReport {
    BoundedQPResult::Status status = BoundedQPResult::Status::Optimal;
    int iterations = 0;
    double torqueResidual = 0.0;  ///< max |A x - tau| [N m or N]
    double kktError = 0.0;        ///< largest KKT violation (stationarity, multiplier signs)
};

/// Static optimization of a model's muscles and actuators, one frame at a time.
class StaticOptimizationTrial {
  public:
    /// pathRows[j]: the PathSet index of muscle j; maxIsometricForce [muscles]; physiology:
    /// force per unit activation of the muscles in the same order (none: the maximum isometric
    /// force); lo/hi: bounds of (a, c) [muscles + actuators]; knownForces (needs physiology): the
    /// muscles, in the same order and with rigid tendons, whose forces at activation 0 (passive
    /// fiber force, damping, the minimum activation's force) at the frame's lengths and speeds
    /// are known: A x = tau - R^T F_0 (Anderson & Pandy 2001). Keeps references to model and
    /// paths.
    StaticOptimizationTrial(const Model& model, const PathSet& paths, std::vector<int> pathRows,
                            Eigen::VectorXd maxIsometricForce,
                            std::optional<InextensibleTendonForce> physiology,
                            std::vector<SOActuatorSpec> actuators, Eigen::VectorXd lo,
                            Eigen::VectorXd hi,
                            std::optional<MuscleSet> knownForces = std::nullopt);

    int numMuscles() const { return nm_; }
    int numActuators() const { return na_; }
    /// One frame at (q, u, qdd) with external body forces (may be null): x = (a, c) out [n] (the
    /// previous frame's multipliers are the warm start); force = (a f, c F_opt) out [n].
    /// Allocation-free.
    SOFrameReport solveFrame(Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
                             const Eigen::Ref<const Eigen::VectorXd>& u,
                             const Eigen::Ref<const Eigen::VectorXd>& qdd,
                             const BodyForces* external, Eigen::Ref<Eigen::VectorXd> x,
                             Eigen::Ref<Eigen::VectorXd> force);
    /// The same at time t [s] with the external loads' body forces at (t, q).
    SOFrameReport solveFrame(Data& data, double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                             const Eigen::Ref<const Eigen::VectorXd>& u,
                             const Eigen::Ref<const Eigen::VectorXd>& qdd,
                             const ExternalLoads& loads, Eigen::Ref<Eigen::VectorXd> x,
                             Eigen::Ref<Eigen::VectorXd> force);
    /// One frame with the generalized forces tau [nu] given (e.g. a controller's desired
    /// torques) instead of inverse dynamics, at the state already in data (setState done): the
    /// same A x = tau problem. Allocation-free.
    SOFrameReport solveTorque(Data& data, const Eigen::Ref<const Eigen::VectorXd>& tau,
                              Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> force);
    /// The last frame's constraint matrix A [nu x n], right-hand side tau [nu] and bounds.
    const Eigen::MatrixXd& A() const { return A_; }
    const Eigen::VectorXd& tau() const { return tau_; }
    const Eigen::VectorXd& lower() const { return lo_; }
    const Eigen::VectorXd& upper() const { return hi_; }
    const BoundedQP& qp() const { return qp_; }
    /// With knownForces: each muscle's force is the known (forward) muscle's own, linearized
    /// at the activations `a` [muscles] (e.g. the last step's; Newton's tangent, central
    /// difference of step 1e-4): F_j(a) ~ F_j(a_j) + F_j'(a_j) (a - a_j), i.e. A's column has
    /// F_j'(a_j) per unit activation above a_min and the known force is F_j(a_j) - F_j'(a_j)
    /// (a_j - a_min) instead of F_j(0). The forward model then makes exactly the optimized force
    /// where the solution is a_j, though the force-velocity relation makes its force nonlinear
    /// in activation (Thelen 2003's maximum shortening velocity scales with 0.25 + 0.75 a),
    /// unlike physiology's force at full activation; repeated at a fixed state the steps are
    /// Newton's iteration for that point. Empty: physiology's force (default). Throws
    /// std::invalid_argument on size or without knownForces.
    void linearizeAt(const Eigen::Ref<const Eigen::VectorXd>& a);
    /// The last frame's known muscle generalized force R^T F_0 [nu] (zero without knownForces;
    /// with linearizeAt the linearization's force at a_min).
    const Eigen::VectorXd& knownTorque() const { return tauKnown_; }

  private:
    SOFrameReport frame(Data& data, const BodyForces* external,
                        const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> x,
                        Eigen::Ref<Eigen::VectorXd> force);
    SOFrameReport solveForTau(Data& data, Eigen::Ref<Eigen::VectorXd> x,
                              Eigen::Ref<Eigen::VectorXd> force);
    const Model& model_;
    const PathSet& paths_;
    std::vector<int> rows_;
    Eigen::VectorXd fmax_;
    std::optional<InextensibleTendonForce> physiology_;
    std::optional<MuscleSet> known_;
    std::vector<SOActuatorSpec> actuators_;
    Eigen::VectorXd lo_, hi_;
    int nu_, nm_, na_;
    BoundedQP qp_;
    Eigen::MatrixXd R_, A_;
    BodyForces external_;
    Eigen::VectorXd lengths_, speeds_, lm_, vm_, fopt_, tau_, w_, mu_, tauKnown_, rhs_;
    Eigen::VectorXd linearAt_, known0_;
    bool linearized_ = false;  // linearizeAt's activations are in use
};

}  // namespace neuromech
