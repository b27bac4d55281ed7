// Tests of neuromech's rigid-body-tree kernels (rigid_body_tree.hpp) against Simbody, the
// reference: every public kernel of kinematics.hpp and dynamics.hpp, and the tree's own mobilizer
// quantities (X_FM, V_FM, body velocities and bias accelerations), at seeded random states of the
// reference models (gait2392, gait10dof18musc, arm26, 2D_gait) and of a synthetic model with
// every joint type, forward and reversed, including CustomJoints with permuted, constant and
// coupled axes. Agreement is required to 1e-12 relative (1e-11 for accelerations and dynamics,
// whose magnitudes mix many terms). Also: the kernels allocate nothing, and Data's lazily
// synchronized Simbody state follows q and u.
#include <Simbody.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "../allocation_counter.hpp"
#include "../test_support.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/frame_math.hpp"
#include "neuromech/multibody/rigid_body_tree.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

constexpr int kStates = 6;

// ---------------------------------------------------------------------------------------------
// The synthetic model: every joint type forward, every type reversed (the joint's parent body in
// the spec hangs below its child), CustomJoints with oblique non-orthogonal axes, rotations
// driven by permuted coordinates, a nonzero constant rotation, coupled translations (splines and
// polynomials) and a six-coordinate CustomJoint; offset frames with orientations on both sides.

FrameSpec frame(const std::string& name, const std::string& body, Eigen::Vector3d t,
                Eigen::Vector3d o) {
    FrameSpec f;
    f.name = name;
    f.body = body;
    f.translation = t;
    f.orientation = o;
    return f;
}

CoordinateSpec coord(const std::string& name, bool rotational = true) {
    CoordinateSpec c;
    c.name = name;
    c.rotational = rotational;
    c.rangeMin = rotational ? -1.2 : -0.4;
    c.rangeMax = rotational ? 1.2 : 0.4;
    return c;
}

TransformAxisSpec axis(std::vector<std::string> coords, Eigen::Vector3d ax, FunctionSpec f) {
    TransformAxisSpec a;
    a.coordinates = std::move(coords);
    a.axis = ax;
    a.function = std::move(f);
    return a;
}

ModelSpec syntheticSpec() {
    ModelSpec s;
    s.name = "all_joints_both_ways";
    s.gravity = Eigen::Vector3d(0.3, -9.7, 0.1);
    const int nb = 21;
    for (int i = 1; i <= nb; ++i) {
        BodySpec b;
        b.name = "b" + std::to_string(i);
        b.mass = 1.0 + 0.37 * i;
        b.massCenter = Eigen::Vector3d(0.01 * i, -0.05 - 0.01 * i, 0.02 - 0.003 * i);
        b.inertia << 0.10 + 0.01 * i, 0.12 + 0.005 * i, 0.08 + 0.007 * i, 0.01, -0.005, 0.002 * i;
        s.bodies.push_back(b);
    }
    int counter = 0;
    auto joint = [&](JointType type, const std::string& name, const std::string& parent,
                     const std::string& child, std::vector<CoordinateSpec> coords) -> JointSpec& {
        ++counter;
        JointSpec j;
        j.name = name;
        j.type = type;
        const double c = 0.1 * counter;
        j.parentFrame = frame(name + "_p", parent, Eigen::Vector3d(0.05, -0.2 + 0.01 * c, 0.03 * c),
                              Eigen::Vector3d(0.3 * std::sin(c), -0.2, 0.5 * std::cos(c)));
        j.childFrame = frame(name + "_c", child, Eigen::Vector3d(0.02 * c, 0.1, -0.01),
                             Eigen::Vector3d(-0.1, 0.2 * c, 0.05));
        j.coordinates = std::move(coords);
        s.joints.push_back(j);
        return s.joints.back();
    };
    auto r3 = [](const std::string& p) {
        return std::vector<CoordinateSpec>{coord(p + "x"), coord(p + "y"), coord(p + "z")};
    };
    auto free6 = [&](const std::string& p) {
        auto c = r3(p + "r");
        for (const char* t : {"tx", "ty", "tz"}) c.push_back(coord(p + t, false));
        return c;
    };
    const FunctionSpec spline =
        FunctionSpec::simmSpline({-1.3, -0.6, 0.0, 0.5, 1.3}, {0.01, 0.02, 0.0, -0.015, 0.03});
    const FunctionSpec natural =
        FunctionSpec::naturalCubicSpline({-1.3, -0.2, 0.4, 1.3}, {-0.2, 0.1, 0.05, 0.3});
    const FunctionSpec poly = FunctionSpec::polynomial({0.01, -0.02, 0.03, 0.05});

    joint(JointType::Free, "free", "ground", "b1", free6("free_"));
    joint(JointType::Ball, "ball", "b1", "b2", r3("ball_"));
    joint(JointType::Gimbal, "gimbal", "b2", "b3", r3("gim_"));
    joint(JointType::Universal, "universal", "b3", "b4", {coord("uni_x"), coord("uni_y")});
    joint(JointType::Pin, "pin", "b4", "b5", {coord("pin_z")});
    joint(JointType::Slider, "slider", "b5", "b6", {coord("slide_x", false)});
    joint(JointType::Planar, "planar", "b1", "b7",
          {coord("pl_rz"), coord("pl_tx", false), coord("pl_ty", false)});
    joint(JointType::Weld, "weld", "b7", "b8", {});
    {  // Six coordinates; rotations driven by permuted coordinates about oblique axes.
        JointSpec& j = joint(JointType::Custom, "custom6", "b1", "b9",
                             {coord("c6_a"), coord("c6_b"), coord("c6_c"), coord("c6_d", false),
                              coord("c6_e", false), coord("c6_f", false)});
        j.spatialTransform[0] =
            axis({"c6_c"}, Eigen::Vector3d(0.3, 0.4, 0.866), FunctionSpec::linear(1.0));
        j.spatialTransform[1] =
            axis({"c6_a"}, Eigen::Vector3d(1, 0.2, 0), FunctionSpec::linear(0.8, 0.1));
        j.spatialTransform[2] = axis({"c6_b"}, Eigen::Vector3d(0, 1, 0.3), spline);
        j.spatialTransform[3] = axis({"c6_d"}, Eigen::Vector3d(1, 0, 0), FunctionSpec::linear(1.0));
        j.spatialTransform[4] = axis({"c6_e"}, Eigen::Vector3d(0.1, 1, 0), poly);
        j.spatialTransform[5] =
            axis({"c6_f"}, Eigen::Vector3d(0, 0.2, 1), FunctionSpec::multiplier(natural, 1.5));
    }
    {  // A nonzero constant first rotation, the second driven by a coordinate (Simbody's H uses
        // angle 0 for the constant), translations coupled to the rotations.
        JointSpec& j =
            joint(JointType::Custom, "custom_const", "b9", "b10", {coord("cc_a"), coord("cc_b")});
        j.spatialTransform[0] = axis({}, Eigen::Vector3d(0, 0, 1), FunctionSpec::constant(0.3));
        j.spatialTransform[1] = axis({"cc_a"}, Eigen::Vector3d(1, 0, 0), FunctionSpec::linear(1.0));
        j.spatialTransform[2] =
            axis({"cc_b"}, Eigen::Vector3d(0, 1, 0), FunctionSpec::linear(-0.7, 0.2));
        j.spatialTransform[3] = axis({"cc_a"}, Eigen::Vector3d(1, 0, 0), spline);
        j.spatialTransform[4] = axis({}, Eigen::Vector3d(0, 1, 0), FunctionSpec::constant(-0.3));
        j.spatialTransform[5] = axis({"cc_b"}, Eigen::Vector3d(0, 0, 1), poly);
    }
    {  // Knee-like: one coordinate drives a rotation and two translations.
        JointSpec& j = joint(JointType::Custom, "knee", "b10", "b11", {coord("knee")});
        j.spatialTransform[0] = axis({"knee"}, Eigen::Vector3d(0, 0, 1), FunctionSpec::linear(1.0));
        j.spatialTransform[1] = axis({}, Eigen::Vector3d(1, 0, 0), FunctionSpec::constant(0.0));
        j.spatialTransform[2] = axis({}, Eigen::Vector3d(0, 1, 0), FunctionSpec::constant(0.0));
        j.spatialTransform[3] = axis({"knee"}, Eigen::Vector3d(1, 0, 0), spline);
        j.spatialTransform[4] = axis({"knee"}, Eigen::Vector3d(0, 1, 0), natural);
        j.spatialTransform[5] = axis({}, Eigen::Vector3d(0, 0, 1), FunctionSpec::constant(0.0));
    }
    // Reversed joints: the spec's parent body (b12..) is not yet in the tree, its child is.
    joint(JointType::Pin, "rev_pin", "b12", "b5", {coord("rpin")});
    joint(JointType::Slider, "rev_slider", "b13", "b6", {coord("rslide", false)});
    joint(JointType::Universal, "rev_universal", "b14", "b3", {coord("runi_x"), coord("runi_y")});
    joint(JointType::Planar, "rev_planar", "b15", "b7",
          {coord("rpl_rz"), coord("rpl_tx", false), coord("rpl_ty", false)});
    joint(JointType::Gimbal, "rev_gimbal", "b16", "b2", r3("rgim_"));
    joint(JointType::Ball, "rev_ball", "b17", "b4", r3("rball_"));
    joint(JointType::Free, "rev_free", "b18", "b8", free6("rfree_"));
    joint(JointType::Weld, "rev_weld", "b19", "b11", {});
    {
        JointSpec& j = joint(JointType::Custom, "rev_custom", "b20", "b10",
                             {coord("rc_a"), coord("rc_b"), coord("rc_c")});
        j.spatialTransform[0] =
            axis({"rc_b"}, Eigen::Vector3d(0.2, 0, 1), FunctionSpec::linear(1.0));
        j.spatialTransform[1] =
            axis({"rc_a"}, Eigen::Vector3d(1, 0.3, 0), FunctionSpec::linear(1.0));
        j.spatialTransform[2] = axis({"rc_c"}, Eigen::Vector3d(0, 1, 0), FunctionSpec::linear(1.0));
        j.spatialTransform[3] = axis({"rc_a"}, Eigen::Vector3d(1, 0, 0), spline);
        j.spatialTransform[4] = axis({"rc_b"}, Eigen::Vector3d(0, 1, 0), poly);
        j.spatialTransform[5] = axis({}, Eigen::Vector3d(0, 0, 1), FunctionSpec::constant(0.05));
    }
    {  // A reversed knee below the reversed weld's body.
        JointSpec& j = joint(JointType::Custom, "rev_knee", "b21", "b19", {coord("rknee")});
        j.spatialTransform[0] =
            axis({"rknee"}, Eigen::Vector3d(0, 0, 1), FunctionSpec::linear(1.0));
        j.spatialTransform[1] = axis({}, Eigen::Vector3d(1, 0, 0), FunctionSpec::constant(0.0));
        j.spatialTransform[2] = axis({}, Eigen::Vector3d(0, 1, 0), FunctionSpec::constant(0.0));
        j.spatialTransform[3] = axis({"rknee"}, Eigen::Vector3d(1, 0, 0), spline);
        j.spatialTransform[4] = axis({"rknee"}, Eigen::Vector3d(0, 1, 0), natural);
        j.spatialTransform[5] = axis({}, Eigen::Vector3d(0, 0, 1), FunctionSpec::constant(0.0));
    }
    for (int i = 1; i <= nb; i += 4) {
        MarkerSpec m;
        m.name = "m" + std::to_string(i);
        m.body = "b" + std::to_string(i);
        m.location = Eigen::Vector3d(0.03 * i, -0.02, 0.1);
        s.markers.push_back(m);
    }
    return s;
}

const char* kSynthetic = "synthetic";

ModelPtr caseModel(const std::string& name) {
    if (name == kSynthetic) {
        static ModelPtr m = Model::build(syntheticSpec());
        return m;
    }
    return referenceModel(name);
}

// ---------------------------------------------------------------------------------------------
// Simbody, the reference: the kernels as computed before the tree existed, on a State of its own.

Eigen::Vector3d eig(const SimTK::Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
Eigen::MatrixXd eig(const SimTK::Matrix& m) {
    Eigen::MatrixXd out(m.nrow(), m.ncol());
    for (int i = 0; i < m.nrow(); ++i)
        for (int j = 0; j < m.ncol(); ++j) out(i, j) = m(i, j);
    return out;
}
Eigen::VectorXd eig(const SimTK::Vector& v) {
    Eigen::VectorXd out(v.size());
    for (int i = 0; i < v.size(); ++i) out[i] = v[i];
    return out;
}
Eigen::Matrix3d eig(const SimTK::Rotation& R) {
    Eigen::Matrix3d out;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out(i, j) = R.asMat33()(i, j);
    return out;
}

struct SimbodyReference {
    const Model& model;
    SimTK::State s;
    explicit SimbodyReference(const Model& m) : model(m), s(m.defaultState()) {}

    const SimTK::SimbodyMatterSubsystem& matter() const { return model.matter(); }
    const SimTK::MobilizedBody& mb(int b) const { return model.mobilizedBody(b); }
    SimTK::MobilizedBodyIndex ix(int b) const { return mb(b).getMobilizedBodyIndex(); }

    void set(const Eigen::VectorXd& q, const Eigen::VectorXd& u) {
        for (int i = 0; i < model.nq(); ++i) s.updQ()[model.stateQIndex(i)] = q[i];
        for (int i = 0; i < model.nu(); ++i) s.updU()[i] = u[i];
        model.system().realize(s, SimTK::Stage::Velocity);
    }
    SimTK::Vector_<SimTK::SpatialVec> bodyForces(bool gravity, const BodyForces* ext) const {
        SimTK::Vector_<SimTK::SpatialVec> F(matter().getNumBodies());
        F.setToZero();
        for (int b = 1; b < model.numBodies(); ++b) {
            if (gravity && model.bodyMass(b) > 0) {
                const SimTK::Vec3 r = mb(b).getBodyRotation(s) * toSimTK(model.bodyMassCenter(b));
                const SimTK::Vec3 f = model.bodyMass(b) * toSimTK(model.gravity());
                F[ix(b)] += SimTK::SpatialVec(r % f, f);
            }
            if (ext) {
                const auto row = ext->row(b);
                F[ix(b)] += SimTK::SpatialVec(SimTK::Vec3(row[0], row[1], row[2]),
                                              SimTK::Vec3(row[3], row[4], row[5]));
            }
        }
        return F;
    }
    Eigen::VectorXd residual(const Eigen::VectorXd& udot, bool gravity,
                             const BodyForces* ext) const {
        SimTK::Vector mobForces(model.nu(), 0.0), ud(model.nu()), r;
        for (int i = 0; i < model.nu(); ++i) ud[i] = udot[i];
        matter().calcResidualForceIgnoringConstraints(s, mobForces, bodyForces(gravity, ext), ud,
                                                      r);
        return eig(r);
    }
    Eigen::VectorXd jacobianTranspose(const BodyForces& F) const {
        SimTK::Vector_<SimTK::SpatialVec> f = bodyForces(false, &F);
        SimTK::Vector out;
        matter().multiplyBySystemJacobianTranspose(s, f, out);
        return eig(out);
    }
    Eigen::MatrixXd massMatrix() const {
        SimTK::Matrix M;
        matter().calcM(s, M);
        return eig(M);
    }
    Eigen::VectorXd minv(const Eigen::VectorXd& v) const {
        SimTK::Vector in(model.nu()), out;
        for (int i = 0; i < model.nu(); ++i) in[i] = v[i];
        matter().multiplyByMInv(s, in, out);
        return eig(out);
    }
    Eigen::MatrixXd stationJacobian(int b, const Eigen::Vector3d& p) const {
        SimTK::Matrix J;
        matter().calcStationJacobian(s, ix(b), toSimTK(p), J);
        return eig(J);
    }
    Eigen::MatrixXd frameJacobian(int b) const {
        SimTK::Matrix J;
        matter().calcFrameJacobian(s, ix(b), SimTK::Vec3(0), J);
        return eig(J);
    }
};

// Max relative errors per quantity: |ours - ref|_max / max(1, |ref|_max), per model.
struct Errors {
    std::map<std::string, double> max;
    void add(const std::string& what, const Eigen::MatrixXd& ours, const Eigen::MatrixXd& ref,
             double divisor = 1.0) {
        const double e = relDiff(ours, ref, 1.0) / divisor;
        double& m = max[what];
        m = std::max(m, e);
    }
};

// Tolerances: 1e-12 relative to max(1, |ref|) for everything computed by products and sums
// (positions, velocities, Jacobians, M, b, g, tau, J^T F); solutions with M (forward dynamics,
// M^-1 v) are compared as error / cond(M), to 1e-14, since any two factorizations differ by
// about eps * cond(M) (up to 6e5 on gait2392, 1e7 on the synthetic model).
double tolerance(const std::string& what) {
    if (what.find("cond(M)") != std::string::npos) return 1e-14;
    return 1e-12;
}

class RigidBodyTreeVsSimbody : public ::testing::TestWithParam<const char*> {};

TEST_P(RigidBodyTreeVsSimbody, EveryKernelMatchesSimbody) {
    const std::string name = GetParam();
    ModelPtr model = caseModel(name);
    if (!model) {
        if (runningInCI()) FAIL() << missingDataMessage(name);
        GTEST_SKIP() << missingDataMessage(name);
    }
    const Model& m = *model;
    const int nb = m.numBodies(), nu = m.nu();
    Data data(m);
    SimbodyReference ref(m);
    std::mt19937 rng(20261213);
    Errors err;
    double condMax = 0.0;
    Eigen::MatrixXd J, Jref;
    for (int t = 0; t < kStates; ++t) {
        const Eigen::VectorXd q = randomPose(m, rng), u = randomVector(nu, rng, 2.0),
                              udot = randomVector(nu, rng, 10.0), v = randomVector(nu, rng);
        BodyForces ext = BodyForces::Zero(nb, 6);
        for (int b = 1; b < nb; ++b) ext.row(b) = randomVector(6, rng, 20.0).transpose();
        setState(m, data, q, u);
        ref.set(q, u);
        const RigidBodyTreeData& td = data.tree;

        // Mobilizers and bodies.
        for (int b = 1; b < nb; ++b) {
            const SimTK::MobilizedBody& mb = ref.mb(b);
            const SimTK::Transform X_FM = mb.getMobilizerTransform(ref.s);
            err.add("X_FM rotation", td.R_FM[b], eig(X_FM.R()));
            err.add("X_FM translation", td.p_FM[b], eig(X_FM.p()));
            const SimTK::SpatialVec V_FM = mb.getMobilizerVelocity(ref.s);
            const TreeJoint& j = m.tree().joint(b);
            Vector6d ours = td.H.middleCols(j.uStart, j.nu) * u.segment(j.uStart, j.nu);
            err.add("V_FM", ours, (Vector6d() << eig(V_FM[0]), eig(V_FM[1])).finished());
            const Eigen::Isometry3d X = calcBodyTransform(m, data, b);
            err.add("body rotation", X.linear(), eig(mb.getBodyRotation(ref.s)));
            err.add("body origin", X.translation(), eig(mb.getBodyOriginLocation(ref.s)));
            const SimTK::SpatialVec V = mb.getBodyVelocity(ref.s);
            err.add("body angular velocity", td.v[b].head<3>(), eig(V[0]));
            err.add("body origin velocity",
                    calcStationVelocity(m, data, b, Eigen::Vector3d::Zero()), eig(V[1]));
            const SimTK::SpatialVec A =
                m.matter().calcBiasForFrameJacobian(ref.s, ref.ix(b), SimTK::Vec3(0));
            err.add("body bias acceleration (angular)", td.aBias[b].head<3>(), eig(A[0]));
            err.add("body bias acceleration (origin)",
                    calcStationJdotU(m, data, b, Eigen::Vector3d::Zero()), eig(A[1]));
            // Stations: the mass center and an offset point.
            for (const Eigen::Vector3d& p :
                 {m.bodyMassCenter(b),
                  Eigen::Vector3d(m.bodyMassCenter(b) + Eigen::Vector3d(0.05, -0.1, 0.07))}) {
                err.add("station position", calcStationPosition(m, data, b, p),
                        eig(mb.findStationLocationInGround(ref.s, toSimTK(p))));
                err.add("station velocity", calcStationVelocity(m, data, b, p),
                        eig(mb.findStationVelocityInGround(ref.s, toSimTK(p))));
                err.add("station jdot u", calcStationJdotU(m, data, b, p),
                        eig(m.matter().calcBiasForStationJacobian(ref.s, ref.ix(b), toSimTK(p))));
                calcStationJacobian(m, data, b, p, J);
                err.add("station Jacobian", J, ref.stationJacobian(b, p));
            }
            calcFrameJacobian(m, data, b, J);
            err.add("frame Jacobian", J, ref.frameJacobian(b));
        }
        // Markers.
        computeMarkerPositions(m, data);
        for (int k = 0; k < m.numMarkers(); ++k)
            err.add("marker positions", data.markers.row(k).transpose(),
                    eig(ref.mb(m.markerBody(k))
                            .findStationLocationInGround(ref.s, toSimTK(m.markerLocation(k)))));
        // Mass center.
        computeCenterOfMass(m, data, true);
        err.add("CoM", data.com, eig(m.matter().calcSystemMassCenterLocationInGround(ref.s)));
        err.add("CoM velocity", data.comVelocity,
                eig(m.matter().calcSystemMassCenterVelocityInGround(ref.s)));
        Eigen::MatrixXd Jc = Eigen::MatrixXd::Zero(3, nu);
        Eigen::Vector3d jdu = Eigen::Vector3d::Zero();
        for (int b = 1; b < nb; ++b) {
            const double w = m.bodyMass(b) / m.totalMass();
            Jc += w * ref.stationJacobian(b, m.bodyMassCenter(b));
            jdu += w * eig(m.matter().calcBiasForStationJacobian(ref.s, ref.ix(b),
                                                                 toSimTK(m.bodyMassCenter(b))));
        }
        err.add("CoM Jacobian", data.comJacobian, Jc);
        err.add("CoM jdot u", data.comJdotU, jdu);
        // Dynamics.
        computeMassMatrix(m, data);
        const Eigen::MatrixXd M = ref.massMatrix();
        err.add("mass matrix", data.M, M);
        computeBias(m, data);
        err.add("bias b(q,u)", data.bias, ref.residual(Eigen::VectorXd::Zero(nu), false, nullptr));
        computeGravity(m, data);
        const Eigen::VectorXd g = ref.residual(Eigen::VectorXd::Zero(nu), true, nullptr) -
                                  ref.residual(Eigen::VectorXd::Zero(nu), false, nullptr);
        err.add("gravity g(q)", data.gravity, g);
        computeInverseDynamics(m, data, udot);
        err.add("inverse dynamics", data.tau, ref.residual(udot, true, nullptr));
        computeInverseDynamics(m, data, udot, &ext);
        const Eigen::VectorXd tauExt = ref.residual(udot, true, &ext);
        err.add("inverse dynamics with external loads", data.tau, tauExt);
        const Eigen::VectorXd eigM =
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues();
        const double cond = eigM.maxCoeff() / eigM.minCoeff();
        condMax = std::max(condMax, cond);
        const Eigen::VectorXd tau = randomVector(nu, rng, 50.0);
        computeForwardDynamics(m, data, tau, &ext);
        err.add("forward dynamics, error / cond(M)", data.qdd,
                ref.minv(tau - ref.residual(Eigen::VectorXd::Zero(nu), true, &ext)), cond);
        computeForwardDynamics(m, data, tauExt, &ext);
        err.add("forward dynamics of ID(udot) = udot, error / cond(M)", data.qdd, udot, cond);
        Eigen::VectorXd out(nu);
        multiplyByMInv(m, data, v, out);
        err.add("minv times v, error / cond(M)", out, ref.minv(v), cond);
        multiplyByM(m, data, v, out);
        err.add("M times v", out, M * v);
        multiplyBySystemJacobianTranspose(m, data, ext, out);
        err.add("J^T F", out, ref.jacobianTranspose(ext));
        // Position-only kernels after setPosition (velocities unset) agree as well.
        setPosition(m, data, q);
        computeMassMatrix(m, data);
        err.add("mass matrix", data.M, M);
        multiplyByMInv(m, data, v, out);
        err.add("minv times v, error / cond(M)", out, ref.minv(v), cond);
        EXPECT_THROW(computeBias(m, data), std::invalid_argument);
    }
    std::printf("  max relative error vs Simbody, %s (%d DoF, %d states, max cond(M) %.1e):\n",
                name.c_str(), nu, kStates, condMax);
    for (const auto& [what, e] : err.max) {
        std::printf("    %-40s %.2e\n", what.c_str(), e);
        EXPECT_LT(e, tolerance(what)) << what << " on " << name;
    }
}

INSTANTIATE_TEST_SUITE_P(Models, RigidBodyTreeVsSimbody,
                         ::testing::Values(kGait2392, kGait10dof, "arm26/arm26.osim",
                                           "gait2d/2D_gait.osim", kSynthetic),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                             std::string n = info.param;
                             if (n.find("2392") != std::string::npos)
                                 return std::string("gait2392");
                             if (n.find("10dof") != std::string::npos)
                                 return std::string("gait10dof18musc");
                             if (n.find("arm26") != std::string::npos) return std::string("arm26");
                             if (n.find("2D_gait") != std::string::npos)
                                 return std::string("gait2d");
                             return std::string("synthetic_all_joints");
                         });

TEST(RigidBodyTree, SyntheticModelHasEveryJointBothWays) {
    ModelPtr m = caseModel(kSynthetic);
    std::map<std::pair<JointModel, bool>, int> seen;
    for (int b : m->tree().order()) ++seen[{m->tree().joint(b).type, m->tree().joint(b).reversed}];
    for (JointModel t : {JointModel::Weld, JointModel::Pin, JointModel::Slider,
                         JointModel::Universal, JointModel::Planar, JointModel::Gimbal,
                         JointModel::Ball, JointModel::Free, JointModel::Custom})
        for (bool rev : {false, true})
            EXPECT_GT(seen[std::make_pair(t, rev)], 0)
                << "joint model " << static_cast<int>(t) << (rev ? " reversed" : "");
}

TEST(RigidBodyTree, DofParentArrayFollowsTheTree) {
    NM_REQUIRE_MODEL(model, kGait2392);
    const RigidBodyTree& t = model->tree();
    ASSERT_EQ(static_cast<int>(t.dofParent().size()), model->nu());
    for (int k = 0; k < model->nu(); ++k) {
        EXPECT_LT(t.dofParent()[k], k);
        // lambda(k) belongs to k's own joint or to an ancestor's.
        const int lk = t.dofParent()[k];
        if (lk < 0) continue;
        bool ancestor = false;
        for (int b = t.dofBody(k); b > 0 && !ancestor; b = t.parent(b))
            ancestor = t.dofBody(lk) == b;
        EXPECT_TRUE(ancestor) << k;
    }
}

TEST(RigidBodyTree, KernelsDoNotAllocate) {
    for (const char* name : {kGait2392, kSynthetic}) {
        ModelPtr model = caseModel(name);
        if (!model) continue;
        const Model& m = *model;
        Data data(m);
        std::mt19937 rng(5);
        const Eigen::VectorXd q = randomPose(m, rng), u = randomVector(m.nu(), rng),
                              a = randomVector(m.nu(), rng);
        Eigen::VectorXd out(m.nu());
        Eigen::MatrixXd J3(3, m.nu()), J6(6, m.nu());
        BodyForces F = BodyForces::Ones(m.numBodies(), 6);
        double sink = 0;
        // The counter works: an Eigen heap vector and a std::vector are seen.
        startAllocationCount();
        {
            Eigen::VectorXd probe = Eigen::VectorXd::Constant(m.nu() + 7, 1.0);
            std::vector<double> probe2(m.nu() + 3, 2.0);
            sink += probe.sum() + probe2.back();
        }
        ASSERT_GE(stopAllocationCount(), 2) << "the allocation counter does not see allocations";
        startAllocationCount();
        for (int rep = 0; rep < 2; ++rep) {
            setPosition(m, data, q);
            computeMassMatrix(m, data);
            computeMarkerPositions(m, data);
            computeCenterOfMass(m, data);
            calcStationJacobian(m, data, 1, Eigen::Vector3d(0.1, 0.2, 0.3), J3);
            calcFrameJacobian(m, data, 1, J6);
            multiplyByMInv(m, data, a, out);
            multiplyBySystemJacobianTranspose(m, data, F, out);
            setState(m, data, q, u);
            computeBias(m, data);
            computeGravity(m, data);
            computeInverseDynamics(m, data, a);
            computeInverseDynamics(m, data, a, &F);
            computeForwardDynamics(m, data, a, &F);
            computeCenterOfMass(m, data, true);
            multiplyByM(m, data, a, out);
            sink += calcStationJdotU(m, data, 1, Eigen::Vector3d::Zero()).sum() +
                    calcStationVelocity(m, data, 1, Eigen::Vector3d::Zero()).sum() +
                    calcBodyTransform(m, data, 1).translation().sum();
        }
        EXPECT_EQ(stopAllocationCount(), 0) << name << " (checksum " << sink << ")";
    }
}

TEST(RigidBodyTree, DataSimbodyStateFollowsQAndU) {
    NM_REQUIRE_MODEL(model, kGait2392);
    const Model& m = *model;
    Data data(m);
    std::mt19937 rng(9);
    for (int t = 0; t < 3; ++t) {
        const Eigen::VectorXd q = randomPose(m, rng), u = randomVector(m.nu(), rng);
        setPosition(m, data, q);
        const SimTK::State& s = data.state;  // synchronized on this read
        EXPECT_GE(s.getSystemStage(), SimTK::Stage::Position);
        for (int b = 1; b < m.numBodies(); ++b) {
            EXPECT_LT(relDiff(eig(m.mobilizedBody(b).getBodyOriginLocation(s)),
                              calcBodyTransform(m, data, b).translation()),
                      1e-13);
        }
        setState(m, data, q, u);
        const SimTK::State& sv = data.state.get();
        EXPECT_GE(sv.getSystemStage(), SimTK::Stage::Velocity);
        for (int b = 1; b < m.numBodies(); ++b)
            EXPECT_LT(
                relDiff(eig(m.mobilizedBody(b).getBodyVelocity(sv)[0]), data.tree.v[b].head<3>()),
                1e-13);
    }
}

}  // namespace
