#pragma once
/// @file rigid_body_tree.hpp
/// neuromech's own rigid-body kernels: a kinematic tree built once from the ModelSpec (in
/// Model::build) and allocation-free recursive algorithms over it (Featherstone 2008, "Rigid Body
/// Dynamics Algorithms", Springer): forward kinematics, CRBA, RNEA, the sparse L^T D L
/// factorization of the mass matrix, Jacobians. They replace Simbody's realize/calc* in the public
/// kernels of kinematics.hpp and dynamics.hpp; Simbody stays the reference in the tests.
///
/// Joint models reproduce Simbody's mobilizers exactly (X_FM(q), the hinge matrix H_FM and its
/// time derivative HDot_FM, reversed mobilizers), including MobilizedBody::FunctionBased for
/// OpenSim's CustomJoint, so that results agree with Simbody (and OpenSim) to rounding.
///
/// Conventions. Every spatial quantity is in Plücker coordinates of the ground frame with the
/// reference point at the ground origin (Featherstone 2008, sec. 2.2): a spatial motion vector is
/// (angular velocity w; linear velocity v_O of the body point at the ground origin), a spatial
/// force is (moment about the ground origin; force). Body indices are the Model's (0 = ground).
/// Generalized speeds u are Simbody's: u = qdot except for Ball and Free joints, whose first
/// three u are the angular velocity of M in F expressed in F (and Free's last three the velocity
/// of M's origin in F, expressed in F).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "neuromech/multibody/function.hpp"

namespace neuromech {

/// A spatial vector: (angular; linear), 6 x 1.
using Vector6d = Eigen::Matrix<double, 6, 1>;
/// Columns of spatial vectors, 6 x n.
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;
/// One spatial force per body (index 0 = ground, ignored), expressed in ground, as (torque [N m];
/// force [N]) acting at the body frame's origin. Shape [nb x 6].
using BodyForces = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

/// Spatial inertia about the ground origin in ground axes, in compact form (Featherstone 2008,
/// sec. 2.13): mass m [kg], first moment h = m c [kg m] (c the mass center, in ground), rotational
/// inertia Io about the ground origin [kg m^2].
struct SpatialInertia {
    double m = 0.0;
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    Eigen::Matrix3d Io = Eigen::Matrix3d::Zero();

    /// Momentum (angular about the origin; linear) [kg m^2/s; kg m/s] of the motion v.
    Vector6d operator*(const Vector6d& v) const {
        Vector6d f;
        f.head<3>() = Io * v.head<3>() + h.cross(v.tail<3>());
        f.tail<3>() = m * v.tail<3>() - h.cross(v.head<3>());
        return f;
    }
    /// Adds another inertia about the same point (composite body).
    SpatialInertia& operator+=(const SpatialInertia& o) {
        m += o.m;
        h += o.h;
        Io += o.Io;
        return *this;
    }
};

/// Motion cross product v x m (Featherstone 2008, sec. 2.9), both spatial motion vectors.
inline Vector6d crossMotion(const Vector6d& v, const Vector6d& m) {
    Vector6d r;
    r.head<3>() = v.head<3>().cross(m.head<3>());
    r.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
    return r;
}
/// Force cross product v x* f (Featherstone 2008, sec. 2.9): v a motion, f a force.
inline Vector6d crossForce(const Vector6d& v, const Vector6d& f) {
    Vector6d r;
    r.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
    r.tail<3>() = v.head<3>().cross(f.tail<3>());
    return r;
}

/// Joint (mobilizer) models, with Simbody's definitions of q, u, X_FM(q) and H_FM(q).
enum class JointModel : std::uint8_t {
    Weld,       ///< no u; X_FM = identity
    Pin,        ///< 1 u: rotation q about F's z
    Slider,     ///< 1 u: translation q along F's x
    Universal,  ///< 2 u: body-fixed rotations about x then y; u = qdot
    Planar,     ///< 3 u: rotation about z, translations along x and y of F; u = qdot
    Gimbal,     ///< 3 u: body-fixed X-Y-Z angles; u = qdot
    Ball,       ///< 3 u: body-fixed X-Y-Z angles q; u = angular velocity of M in F, in F
    Free,   ///< 6 u: Ball's rotation, then translation q[3..5] of M's origin in F; u[3..5] = its
            ///< velocity in F
    Custom  ///< 1-6 u: Simbody MobilizedBody::FunctionBased (OpenSim CustomJoint); u = qdot
};

/// The joint that attaches one body to its parent, with the body's mass properties.
/// Frames: P parent body, F fixed on P, M fixed on the body B. "Defined" frames are the
/// mobilizer's own (F0, M0): for a reversed mobilizer the formula gives X_MF(q), and X_FM is its
/// inverse, as in Simbody.
struct TreeJoint {
    int body = 0;    ///< this body (Model index, >= 1)
    int parent = 0;  ///< inboard body (Model index, 0 = ground)
    JointModel type = JointModel::Weld;
    bool reversed = false;  ///< Simbody MobilizedBody::Reverse
    int uStart = 0;         ///< first column of this joint in u (and q)
    int nu = 0;             ///< number of u (== number of q)
    Eigen::Matrix3d R_PF = Eigen::Matrix3d::Identity();  ///< F in P
    Eigen::Vector3d p_PF = Eigen::Vector3d::Zero();      ///< [m]
    Eigen::Matrix3d R_MB = Eigen::Matrix3d::Identity();  ///< B in M (inverse of the spec's X_BM)
    Eigen::Vector3d p_MB = Eigen::Vector3d::Zero();      ///< [m]
    bool identityR_PF = true, identityR_MB = true;  ///< exact identities (set by addJoint): skipped
    double mass = 0.0;                              ///< [kg]
    Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< mass center in B [m]
    Eigen::Matrix3d inertiaCom =
        Eigen::Matrix3d::Zero();  ///< about the mass center, B axes [kg m^2]
    // Custom (FunctionBased): rotations about the unit columns of axesRot by f[0..2], then the
    // translation sum f[3+i] * axesTrans.col(i); coordinate[a] is the local u index driving axis a
    // (-1: the function is a constant of no coordinate).
    std::array<Function1D, 6> functions;
    std::array<int, 6> coordinate{{-1, -1, -1, -1, -1, -1}};
    std::array<double, 6> constantValue{};  ///< f_a(0) for axes of no coordinate (set by addJoint)
    Eigen::Matrix3d axesRot = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d axesTrans = Eigen::Matrix3d::Identity();
};

/// The kinematic tree of a Model: bodies in an order where parents come before children, their
/// joints, and the DoF parent array. Immutable after Model::build; shared by all Data.
class RigidBodyTree {
  public:
    /// An empty tree (for Model's members before building).
    RigidBodyTree() = default;
    /// Starts a tree of `numBodies` bodies (including ground) and `nu` speeds, gravity in ground.
    RigidBodyTree(int numBodies, int nu, const Eigen::Vector3d& gravity);
    /// Adds the joint of body j.body; joints must be added parents first, with consecutive u.
    void addJoint(TreeJoint j);
    /// Checks that every body has a joint and fills the derived arrays. Throws on inconsistency.
    void finalize();

    /// Number of bodies including ground.
    int numBodies() const { return static_cast<int>(joints_.size()); }
    /// Number of generalized speeds.
    int nu() const { return nu_; }
    /// Bodies (Model indices, ground excluded) in tree order: parents before children.
    const std::vector<int>& order() const { return order_; }
    /// The joint of body b (b >= 1).
    const TreeJoint& joint(int b) const { return joints_[b]; }
    /// Parent body of b (0 = ground; -1 for ground itself).
    int parent(int b) const { return b == 0 ? -1 : joints_[b].parent; }
    /// The DoF parent array lambda of Featherstone (2008), sec. 6.5: for u index k, the nearest
    /// u index of an ancestor (k - 1 inside a multi-DoF joint), or -1.
    const std::vector<int>& dofParent() const { return dofParent_; }
    /// The body whose joint owns u index k.
    int dofBody(int k) const { return dofBody_[k]; }
    /// Gravity in ground [m/s^2].
    const Eigen::Vector3d& gravity() const { return gravity_; }
    /// Sum of the body masses [kg].
    double totalMass() const { return totalMass_; }

  private:
    std::vector<TreeJoint> joints_;  // by body index; [0] is ground (unused)
    std::vector<bool> added_;
    std::vector<int> order_, dofParent_, dofBody_;
    int nu_ = 0;
    Eigen::Vector3d gravity_ = Eigen::Vector3d::Zero();
    double totalMass_ = 0.0;
};

/// Per-Data buffers of the tree kernels (sizes fixed at construction; nothing allocates later).
/// Filled in stages: position (forwardKinematics), velocity (forwardVelocities).
struct RigidBodyTreeData {
    /// Empty buffers (for containers); use the sized constructor.
    RigidBodyTreeData() = default;
    /// Buffers sized for `tree`, zeroed; stage flags false.
    explicit RigidBodyTreeData(const RigidBodyTree& tree);

    // Position stage, per body (index 0 = ground).
    std::vector<Eigen::Matrix3d> R;       ///< R_GB, body orientation in ground
    std::vector<Eigen::Vector3d> p;       ///< p_GB, body origin in ground [m]
    std::vector<Eigen::Matrix3d> R_GF;    ///< joint frame F in ground
    std::vector<Eigen::Vector3d> p_GF;    ///< [m]
    std::vector<Eigen::Matrix3d> R_FM;    ///< mobilizer rotation (after reversal)
    std::vector<Eigen::Vector3d> p_FM;    ///< mobilizer translation, in F [m]
    std::vector<SpatialInertia> inertia;  ///< body spatial inertia about the ground origin
                                          ///< (filled on demand: see inertiaValid)
    Matrix6Xd H0;  ///< H_F0M0 as defined (before reversal), (w; v of M0's origin) in F0 [6 x nu]
    Matrix6Xd H;   ///< H_FM after reversal, (w; v of M's origin) in F [6 x nu]
    Matrix6Xd S;  ///< motion subspace columns, Plücker in ground: body velocity = sum S u [6 x nu]
    std::vector<Vector6d> customValues;  ///< FunctionBased: the six function values f_a(q)
    std::vector<Eigen::Matrix<double, 6, 6>> customFq;  ///< FunctionBased: d f_a / d u_k (6 x nu)
    std::vector<Vector6d> customD2;  ///< FunctionBased: f_a'' of each axis' coordinate (0 if none)
    std::vector<Eigen::Matrix3d> customW;  ///< FunctionBased: [a0, R(f0) a1, R(f0) R(f1) a2]

    // Velocity stage, per body.
    std::vector<Vector6d> v;      ///< spatial velocity of the body [rad/s; m/s]
    std::vector<Vector6d> aBias;  ///< spatial acceleration at udot = 0 (Jdot u) [rad/s^2; m/s^2]

    // Scratch of the dynamics kernels.
    std::vector<Vector6d> a, f;             ///< accelerations, forces per body
    std::vector<SpatialInertia> composite;  ///< composite-rigid-body inertias
    Eigen::MatrixXd LD;  ///< L^T D L factors of M: strict lower part L, diagonal D [nu x nu]

    bool positionValid = false;  ///< forwardKinematics done at the current q
    bool inertiaValid = false;   ///< `inertia` filled at the current q (by the dynamics kernels)
    bool velocityValid = false;  ///< forwardVelocities done at the current q, u
    bool factorValid = false;    ///< LD holds the factorization at the current q
};

// ---------------------------------------------------------------------------------------------
// Tree kernels. `q`, `u` point to nu values (coordinates and speeds in Model order).

/// Position stage: body transforms, joint frames and motion subspaces S in ground. Invalidates
/// the velocity stage, the body inertias and the mass-matrix factorization.
void forwardKinematics(const RigidBodyTree& tree, RigidBodyTreeData& d, const double* q);
/// Fills d.inertia (body spatial inertias about the ground origin) at the current pose unless
/// already done; the dynamics kernels (CRBA, RNEA) call it.
void updateBodyInertias(const RigidBodyTree& tree, RigidBodyTreeData& d);
/// Velocity stage (after forwardKinematics at the same q): body spatial velocities and the bias
/// accelerations at udot = 0 (the c_J + v x v_J terms of Featherstone 2008, sec. 5.3, summed
/// along the tree). `q` is the pose given to forwardKinematics.
void forwardVelocities(const RigidBodyTree& tree, RigidBodyTreeData& d, const double* q,
                       const double* u);

/// Mass matrix by the composite-rigid-body algorithm (Featherstone 2008, sec. 6.2), in ground
/// coordinates. M must be nu x nu (both triangles are written).
void compositeRigidBody(const RigidBodyTree& tree, RigidBodyTreeData& d,
                        Eigen::Ref<Eigen::MatrixXd> M);
/// Factors M = L^T D L in d.LD exploiting the tree's branch-induced sparsity (Featherstone 2008,
/// sec. 6.5); sets d.factorValid.
void factorMassMatrix(const RigidBodyTree& tree, RigidBodyTreeData& d, const Eigen::MatrixXd& M);
/// x <- M^-1 x with the factors in d.LD (Featherstone 2008, sec. 6.5 back-substitution).
void solveMassMatrix(const RigidBodyTree& tree, const RigidBodyTreeData& d,
                     Eigen::Ref<Eigen::VectorXd> x);

/// Recursive Newton-Euler inverse dynamics (Featherstone 2008, sec. 5.3, ground coordinates):
/// tau = M udot + [b(q,u) if withVelocity] + [g(q) if withGravity] - J^T F_ext. `udot` may be
/// null (zero); `external` may be null. Needs the position stage (and velocity if withVelocity).
void inverseDynamics(const RigidBodyTree& tree, RigidBodyTreeData& d, const double* udot,
                     bool withVelocity, bool withGravity, const BodyForces* external,
                     Eigen::Ref<Eigen::VectorXd> tau);
/// out = J^T F: generalized forces [nu] of body spatial forces F [nb x 6] (rows: torque [N m];
/// force [N], in ground, at each body origin); the transpose of the system Jacobian, as
/// Simbody's multiplyBySystemJacobianTranspose. Needs the position stage.
void bodyForcesToGeneralized(const RigidBodyTree& tree, RigidBodyTreeData& d, const BodyForces& F,
                             Eigen::Ref<Eigen::VectorXd> out);

/// Station Jacobian [3 x nu] of the point at `station` (body frame [m]) on `body`: v = J u.
void stationJacobian(const RigidBodyTree& tree, const RigidBodyTreeData& d, int body,
                     const Eigen::Vector3d& station, Eigen::Ref<Eigen::MatrixXd> J);
/// Frame Jacobian [6 x nu]: rows (angular velocity; velocity of the body origin), in ground.
void frameJacobian(const RigidBodyTree& tree, const RigidBodyTreeData& d, int body,
                   Eigen::Ref<Eigen::MatrixXd> J);
/// Classical acceleration [m/s^2] in ground of a body-fixed point at udot = 0 (Jdot u); needs
/// the velocity stage.
Eigen::Vector3d stationJdotU(const RigidBodyTreeData& d, int body, const Eigen::Vector3d& station);
/// Velocity [m/s] in ground of a body-fixed point; needs the velocity stage.
Eigen::Vector3d stationVelocity(const RigidBodyTreeData& d, int body,
                                const Eigen::Vector3d& station);
/// System mass center [m] and its Jacobian J [3 x nu] (Jacobian optional: pass nullptr);
/// with the velocity stage and non-null outputs, also its velocity [m/s] and Jdot u [m/s^2].
void centerOfMass(const RigidBodyTree& tree, RigidBodyTreeData& d, Eigen::Vector3d& com,
                  Eigen::MatrixXd* J, Eigen::Vector3d* velocity, Eigen::Vector3d* jdotu);

}  // namespace neuromech
