// Muscle-driven forward dynamics: state layout, identities of the derivative (rigid-body
// equations by inverse dynamics, lengthening speeds, work-energy over an integration), purity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "../test_support.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/sim/integrator.hpp"
#include "neuromech/sim/muscle_driven_dynamics.hpp"

using namespace neuromech;

namespace {
const char* kArm26 = "arm26/arm26_v40000.osim";

// A state near the default with random pose, speeds, activations in [0.05, 0.6] and fiber
// lengths at equilibrium.
Eigen::VectorXd randomState(const MuscleDrivenModel& m, MuscleDrivenData& ws, std::mt19937& rng) {
    Eigen::VectorXd x = m.defaultState();
    x.head(m.nq()) = test::randomPose(m.model(), rng);
    x.segment(m.nq(), m.nu()) = test::randomVector(m.nu(), rng, 0.5);
    std::uniform_real_distribution<double> act(0.05, 0.6);
    for (int i = 0; i < m.numMuscles(); ++i)
        if (m.activationIndex(i) >= 0) x[m.activationIndex(i)] = act(rng);
    equilibrateMuscles(m, ws, x, Eigen::VectorXd::Constant(m.numMuscles(), 0.2));
    return x;
}
}  // namespace

TEST(MuscleDrivenDynamics, Arm26StateLayoutAndNames) {
    NM_REQUIRE_MODEL(model, kArm26);
    MuscleDrivenModel m(model);
    ASSERT_EQ(m.numMuscles(), 6);
    EXPECT_EQ(m.numStates(), 2 + 2 + 6 + 6);
    EXPECT_EQ(m.stateNames()[0], "/jointset/r_shoulder/r_shoulder_elev/value");
    EXPECT_EQ(m.stateNames()[3], "/jointset/r_elbow/r_elbow_flex/speed");
    EXPECT_EQ(m.stateNames()[4], "/forceset/TRIlong/activation");
    EXPECT_EQ(m.stateNames()[10], "/forceset/TRIlong/fiber_length");
    EXPECT_EQ(m.legacyStateNames()[3], "r_elbow_flex_u");
    EXPECT_EQ(m.legacyStateNames()[15], "BRA.fiber_length");
    EXPECT_EQ(m.activationIndex(5), 9);
    EXPECT_EQ(m.fiberStateIndex(0), 10);
    EXPECT_EQ(m.fiberStateKind(0), FiberStateKind::FiberLength);
}

TEST(MuscleDrivenDynamics, DerivativeSatisfiesEquationsOfMotion) {
    // udot from the derivative, put through inverse dynamics (RNEA, an independent path), gives
    // back the muscles' generalized forces R^T F_T; qdot = u; adot and fiber rate are the
    // muscle models'.
    for (const char* file : {kArm26, test::kGait10dof}) {
        NM_REQUIRE_MODEL(model, file);
        MuscleDrivenModel m(model);
        MuscleDrivenData ws(m);
        std::mt19937 rng(7);
        for (int trial = 0; trial < 5; ++trial) {
            const Eigen::VectorXd x = randomState(m, ws, rng);
            Eigen::VectorXd e(m.numMuscles());
            for (int i = 0; i < m.numMuscles(); ++i)
                e[i] = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
            Eigen::VectorXd xdot(m.numStates());
            computeMuscleDrivenDerivative(m, ws, 0.0, x, e, xdot);
            EXPECT_EQ(xdot.head(m.nq()), x.segment(m.nq(), m.nu()));
            const Eigen::VectorXd tauMuscles = ws.momentArms.transpose() * ws.tensions;
            Data d(m.model());
            setState(m.model(), d, x.head(m.nq()), x.segment(m.nq(), m.nu()));
            computeInverseDynamics(m.model(), d, xdot.segment(m.nq(), m.nu()));
            const double scale = 1.0 + tauMuscles.cwiseAbs().maxCoeff();
            EXPECT_LT((d.tau - tauMuscles).cwiseAbs().maxCoeff(), 1e-9 * scale) << file;
            for (int i = 0; i < m.numMuscles(); ++i) {
                const int ia = m.activationIndex(i), ifs = m.fiberStateIndex(i);
                EXPECT_EQ(xdot[ia], m.muscles().activationDerivative(i, e[i], x[ia]));
                const MuscleState s =
                    m.muscles().state(i, x[ia], ws.lengths[i], ws.speeds[i], x[ifs]);
                EXPECT_EQ(xdot[ifs], s.fiberVelocity);
                EXPECT_EQ(ws.tensions[i], s.tendonForce);
            }
        }
    }
}

TEST(MuscleDrivenDynamics, LengtheningSpeedsFromMomentArmsMatchPathSpeeds) {
    // v_MT = -R u against the PathSet's own point-velocity sum (arm26 wraps over cylinders and
    // ellipsoids; gait10dof has moving path points).
    for (const char* file : {kArm26, test::kGait10dof}) {
        NM_REQUIRE_MODEL(model, file);
        MuscleDrivenModel m(model);
        MuscleDrivenData ws(m);
        std::mt19937 rng(11);
        for (int trial = 0; trial < 10; ++trial) {
            const Eigen::VectorXd x = randomState(m, ws, rng);
            Eigen::VectorXd xdot(m.numStates());
            computeMuscleDrivenDerivative(m, ws, 0.0, x,
                                          Eigen::VectorXd::Constant(m.numMuscles(), 0.1), xdot);
            Eigen::VectorXd v(m.numMuscles());
            m.paths().computeSpeeds(m.model(), ws.data, v);
            EXPECT_LT((ws.speeds - v).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + v.cwiseAbs().maxCoeff()))
                << file;
        }
    }
}

TEST(MuscleDrivenDynamics, WorkOfTendonForcesEqualsChangeOfMechanicalEnergy) {
    // d/dt (T + V) = tau_muscles . u = -sum F_T v_MT: integrate the muscles' power along the
    // trajectory and compare with the kinetic + gravitational energy at the end.
    NM_REQUIRE_MODEL(model, kArm26);
    MuscleDrivenModel m(model);
    MuscleDrivenData ws(m);
    const int n = m.numStates();
    Eigen::VectorXd y = Eigen::VectorXd::Zero(n + 1);
    std::mt19937 rng(3);
    y.head(n) = randomState(m, ws, rng);
    const Eigen::VectorXd e = Eigen::VectorXd::LinSpaced(m.numMuscles(), 0.1, 0.8);
    auto energy = [&](const Eigen::VectorXd& x) {
        Data d(m.model());
        setState(m.model(), d, x.head(m.nq()), x.segment(m.nq(), m.nu()));
        computeMassMatrix(m.model(), d);
        computeCenterOfMass(m.model(), d);
        const Eigen::VectorXd u = x.segment(m.nq(), m.nu());
        return 0.5 * u.dot(d.M * u) - m.model().totalMass() * m.model().gravity().dot(d.com);
    };
    const double e0 = energy(y.head(n));
    IntegratorSettings s;
    s.accuracy = 1e-10;
    s.absoluteTolerance = 1e-12;
    DormandPrince45 dp(n + 1, s);
    Eigen::VectorXd xdot(n);
    dp.integrate(
        [&](double t, const Eigen::VectorXd& yy, Eigen::VectorXd& dy) {
            computeMuscleDrivenDerivative(m, ws, t, yy.head(n), e, xdot);
            dy.head(n) = xdot;
            dy[n] = -ws.tensions.dot(ws.speeds);
        },
        0.0, y, {0.3}, [](double, const Eigen::VectorXd&) {});
    const double work = y[n];
    EXPECT_GT(std::abs(work), 1e-3);  // the muscles did work
    EXPECT_NEAR(energy(y.head(n)) - e0, work, 1e-7 * (1.0 + std::abs(work)));
}

TEST(MuscleDrivenDynamics, DerivativeIsPureAndMatchesFiniteDifferencesOfItsTrajectory) {
    // Same inputs give bitwise the same output, whatever was evaluated in between; and a short
    // accurate integration moves x by xdot dt to second order (central difference).
    NM_REQUIRE_MODEL(model, test::kGait10dof);
    MuscleDrivenModel m(model);
    MuscleDrivenData ws(m);
    std::mt19937 rng(5);
    const Eigen::VectorXd x = randomState(m, ws, rng), other = randomState(m, ws, rng);
    const Eigen::VectorXd e = Eigen::VectorXd::Constant(m.numMuscles(), 0.3);
    Eigen::VectorXd a(m.numStates()), b(m.numStates()), c(m.numStates());
    computeMuscleDrivenDerivative(m, ws, 0.0, x, e, a);
    computeMuscleDrivenDerivative(m, ws, 0.0, other, e, c);
    computeMuscleDrivenDerivative(m, ws, 0.0, x, e, b);
    EXPECT_EQ(a, b);
    // Integrate to +h and -h and compare the central difference with xdot.
    const double h = 2e-6;
    IntegratorSettings s;
    s.accuracy = 1e-12;
    s.absoluteTolerance = 1e-14;
    s.initialStep = 1e-7;
    auto flow = [&](double dt) {
        DormandPrince45 dp(m.numStates(), s);
        Eigen::VectorXd y = x;
        const double sign = dt > 0 ? 1.0 : -1.0;
        dp.integrate(
            [&](double t, const Eigen::VectorXd& yy, Eigen::VectorXd& dy) {
                computeMuscleDrivenDerivative(m, ws, sign * t, yy, e, dy);
                dy *= sign;
            },
            0.0, y, {std::abs(dt)}, [](double, const Eigen::VectorXd&) {});
        return y;
    };
    const Eigen::VectorXd fd = (flow(h) - flow(-h)) / (2 * h);
    for (int k = 0; k < m.numStates(); ++k)
        EXPECT_NEAR(fd[k], a[k], 1e-5 * (1.0 + std::abs(a[k]))) << m.stateNames()[k];
}

TEST(MuscleDrivenDynamics, AppliedForceHookAddsGeneralizedAndBodyForces) {
    // A generalized force tau_x and a body force F give udot = M^-1 (R^T F_T + tau_x + J^T F - b -
    // g).
    NM_REQUIRE_MODEL(model, kArm26);
    MuscleDrivenModel m(model);
    MuscleDrivenData ws(m);
    std::mt19937 rng(9);
    const Eigen::VectorXd x = randomState(m, ws, rng);
    const Eigen::VectorXd e = Eigen::VectorXd::Constant(m.numMuscles(), 0.2);
    const int body = m.model().bodyIndex("r_humerus");
    const Eigen::Vector3d point(0.01, -0.2, 0.0), force(3.0, -5.0, 2.0);
    AppliedForceFunction hook = [&](double, const Model& mm, const Data& d,
                                    Eigen::Ref<Eigen::VectorXd> tau, BodyForces& F) {
        tau[1] += 1.5;
        addPointForce(mm, d, F, body, point, force);
    };
    Eigen::VectorXd xdot(m.numStates()), plain(m.numStates());
    computeMuscleDrivenDerivative(m, ws, 0.0, x, e, xdot, &hook);
    const Eigen::VectorXd tauMuscles = ws.muscleGeneralizedForces;
    computeMuscleDrivenDerivative(m, ws, 0.0, x, e, plain);
    // M (udot - udot_plain) = tau_x + J_p^T F.
    Data d(m.model());
    setState(m.model(), d, x.head(m.nq()), x.segment(m.nq(), m.nu()));
    computeMassMatrix(m.model(), d);
    Eigen::MatrixXd J;
    calcStationJacobian(m.model(), d, body, point, J);
    Eigen::VectorXd expected = J.transpose() * force;
    expected[1] += 1.5;
    const Eigen::VectorXd got = d.M * (xdot - plain).segment(m.nq(), m.nu());
    EXPECT_LT((got - expected).cwiseAbs().maxCoeff(),
              1e-9 * (1.0 + expected.cwiseAbs().maxCoeff()));
    EXPECT_EQ(tauMuscles, ws.muscleGeneralizedForces);
}

TEST(MuscleDrivenDynamics, BadInputs) {
    NM_REQUIRE_MODEL(model, kArm26);
    MuscleDrivenModel m(model);
    MuscleDrivenData ws(m);
    Eigen::VectorXd xdot(m.numStates());
    EXPECT_CONTAINS(test::thrownMessage<std::invalid_argument>([&] {
                        computeMuscleDrivenDerivative(m, ws, 0.0, m.defaultState(),
                                                      Eigen::VectorXd::Zero(5), xdot);
                    }),
                    "excitations has size 5 but the model expects 6");
}

TEST(MuscleDrivenDynamics, LockedCoordinatesMatchTheWeldedModel) {
    // gait2392 with the 19-DoF balance configuration's coordinates (hip rotation, mtp) locked
    // through <locked> against the same model reduced by lockCoordinates (those joints welded
    // at the locked values; an independent tree): same muscle lengths, moment arms and forces,
    // same free accelerations, and zero rates for the locked coordinates, at seeded states
    // with contact-like body forces from the hook.
    NM_REQUIRE_SPEC(spec, test::kGait2392);
    const std::vector<std::string> lock = {"hip_rotation_r", "hip_rotation_l", "mtp_angle_r",
                                           "mtp_angle_l"};
    ModelSpec flagged = *spec;
    for (JointSpec& j : flagged.joints)
        for (CoordinateSpec& c : j.coordinates)
            if (std::find(lock.begin(), lock.end(), c.name) != lock.end()) c.locked = true;
    MuscleDrivenModel a(Model::build(flagged));
    MuscleDrivenModel b(Model::build(lockCoordinates(*spec, lock)));
    ASSERT_EQ(a.nu(), 23);
    ASSERT_EQ(b.nu(), 19);
    ASSERT_EQ(a.lockedCoordinates().size(), 4u);
    ASSERT_EQ(a.numMuscles(), b.numMuscles());
    MuscleDrivenData wa(a), wb(b);
    // Coordinate i of b is coordinate map[i] of a.
    std::vector<int> map;
    for (const std::string& n : b.model().coordinateNames())
        map.push_back(a.model().coordinateIndex(n));
    EXPECT_EQ(map, a.freeCoordinates());
    const int nma = a.nq() + a.nu(), nmb = b.nq() + b.nu();
    ASSERT_EQ(a.numStates() - nma, b.numStates() - nmb);
    // Body forces on the feet (calcn, toes) from the hook, the same in both trees.
    const AppliedForceFunction feet = [](double, const Model& model, const Data& data,
                                         Eigen::Ref<Eigen::VectorXd> tau, BodyForces& f) {
        for (const char* body : {"calcn_r", "toes_l"})
            addPointForce(model, data, f, model.bodyIndex(body), Eigen::Vector3d(0.02, 0, 0.01),
                          Eigen::Vector3d(30.0, 400.0, -20.0));
        tau[model.coordinateIndex("knee_angle_r")] += 5.0;
    };
    std::mt19937 rng(2392);
    for (int trial = 0; trial < 3; ++trial) {
        Eigen::VectorXd xa = a.defaultState();
        for (int i : a.freeCoordinates())
            xa[i] += std::uniform_real_distribution<double>(-0.15, 0.15)(rng);
        xa.segment(a.nq(), a.nu()) = test::randomVector(a.nu(), rng, 0.5);  // locked u ignored
        std::uniform_real_distribution<double> act(0.05, 0.5);
        for (int i = 0; i < a.numMuscles(); ++i) xa[a.activationIndex(i)] = act(rng);
        const Eigen::VectorXd e = Eigen::VectorXd::Constant(a.numMuscles(), 0.3);
        equilibrateMuscles(a, wa, xa, e);
        Eigen::VectorXd xb(b.numStates());
        for (int i = 0; i < b.nq(); ++i) {
            xb[i] = xa[map[i]];
            xb[b.nq() + i] = xa[a.nq() + map[i]];
        }
        xb.tail(b.numStates() - nmb) = xa.tail(a.numStates() - nma);
        Eigen::VectorXd da(a.numStates()), db(b.numStates());
        computeMuscleDrivenDerivative(a, wa, 0.0, xa, e, da, &feet);
        computeMuscleDrivenDerivative(b, wb, 0.0, xb, e, db, &feet);
        EXPECT_LT((wa.lengths - wb.lengths).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT((wa.tensions - wb.tensions).cwiseAbs().maxCoeff(),
                  1e-9 * wb.tensions.cwiseAbs().maxCoeff());
        for (int i = 0; i < b.nu(); ++i) {
            EXPECT_LT((wa.momentArms.col(map[i]) - wb.momentArms.col(i)).cwiseAbs().maxCoeff(),
                      1e-12);
            EXPECT_NEAR(da[map[i]], db[i], 1e-14) << b.model().coordinateNames()[i];
            EXPECT_NEAR(da[a.nq() + map[i]], db[b.nq() + i],
                        1e-8 * (1.0 + std::abs(db[b.nq() + i])))
                << b.model().coordinateNames()[i];
        }
        for (int i : a.lockedCoordinates()) {
            EXPECT_EQ(da[i], 0.0);
            EXPECT_EQ(da[a.nq() + i], 0.0);
        }
        const Eigen::VectorXd ra = da.tail(a.numStates() - nma), rb = db.tail(b.numStates() - nmb);
        EXPECT_LT((ra - rb).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + rb.cwiseAbs().maxCoeff()));
    }
}
