// BalanceController on the 19-DoF gait2392 model standing on three right-foot points: the task
// accelerations reach the torque stage exactly 60 ms later at several control rates, the
// references are the surrogate of eq. 1 at the CoM projection, the floating base gets no
// torque, and compatible tasks give the same torques in any priority order.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../allocation_counter.hpp"
#include "control_fixtures.hpp"
#include "neuromech/control/balance_controller.hpp"
#include "neuromech/multibody/scaling.hpp"
#include "neuromech/muscle/muscle_reader.hpp"
#include "neuromech/optim/static_optimization_allocation.hpp"

using namespace neuromech;

namespace {

BalanceControllerSettings settingsFor(const Model& model, double rate) {
    BalanceControllerSettings s;
    s.controlRate = rate;
    s.gains = PidGains{10.0, 1.0, 4.0, 0.05};
    s.swingBody = model.bodyIndex("calcn_l");
    s.torsoBody = model.bodyIndex("torso");
    s.torsoStation = Eigen::Vector3d(0, 0.3, 0);
    std::mt19937 rng(7);
    std::normal_distribution<double> n(0.0, 0.1);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) s.surrogate(i, j) = n(rng);
    s.comReference = Eigen::Vector3d(0.02, 0.9, -0.05);
    for (const auto& p : test::footPoints())
        s.supportPoints.push_back({model.bodyIndex("calcn_r"), p});
    return s;
}

// The capture-point tests' pose at rest (the left knee bent): its CoM and the support points'
// bounding box and centroid [m, ground].
struct RestPose {
    Eigen::VectorXd q, u;
    Eigen::Vector3d com, lo, hi, centroid;
};

RestPose restPose(const Model& model, const BalanceControllerSettings& s, Data& data) {
    RestPose r;
    r.q = model.defaultQ();
    r.q[model.coordinateIndex("knee_angle_l")] = -0.8;
    r.u = Eigen::VectorXd::Zero(model.nu());
    setState(model, data, r.q, r.u);
    computeCenterOfMass(model, data, false);
    r.com = data.com;
    r.lo = Eigen::Vector3d::Constant(1e9);
    r.hi = -r.lo;
    r.centroid.setZero();
    for (const ContactPoint& p : s.supportPoints) {
        const Eigen::Vector3d x = calcStationPosition(model, data, p.body, p.station);
        r.lo = r.lo.cwiseMin(x), r.hi = r.hi.cwiseMax(x);
        r.centroid += x / static_cast<double>(s.supportPoints.size());
    }
    return r;
}

}  // namespace

TEST(BalanceController, DelaysTaskAccelerationsBy60msAtAnyRate) {
    NM_REQUIRE_BALANCE_MODEL(model);
    for (double rate : {100.0, 200.0, 500.0, 1000.0}) {
        const BalanceControllerSettings s = settingsFor(*model, rate);
        BalanceController c(model, s);
        c.initialize(*model);
        const int N = static_cast<int>(std::lround(0.06 * rate));
        ASSERT_EQ(c.delaySamples(), N);
        Data data(*model);
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> d(-0.05, 0.05);
        std::vector<Eigen::VectorXd> cmd;
        ControllerOutput out{Eigen::VectorXd::Zero(model->nu()), Eigen::VectorXd()};
        for (int k = 0; k < N + 8; ++k) {
            Eigen::VectorXd q = model->defaultQ(), u = Eigen::VectorXd::Zero(model->nu());
            for (int i = 0; i < q.size(); ++i) q[i] += d(rng), u[i] = 10 * d(rng);
            setState(*model, data, q, u);
            ControllerInput in{k / rate, model.get(), &data, &q, &u, nullptr};
            c.compute(in, out);
            cmd.push_back(c.commandedAccelerations());
            if (k < N)
                EXPECT_EQ(c.appliedAccelerations().norm(), 0.0) << rate;
            else
                EXPECT_EQ((c.appliedAccelerations() - cmd[k - N]).norm(), 0.0)
                    << "rate " << rate << " tick " << k;
            // References: the CoM target, the surrogate at the CoM ground projection.
            computeCenterOfMass(*model, data, true);
            Eigen::Matrix<double, 6, 1> phi;
            const double X = data.com[0], Y = data.com[2];
            phi << 1, X, Y, X * X, X * Y, Y * Y;
            EXPECT_LT((c.references().tail<6>() - s.surrogate * phi).norm(), 1e-14);
            EXPECT_EQ((c.references().head<3>() - s.comReference).norm(), 0.0);
            // PID on the CoM: kp e + ki I + kd (0 - xdot) (the integral is zero at tick 0).
            if (k == 0) {
                const Eigen::Vector3d a =
                    s.gains.kp * (s.comReference - data.com) - s.gains.kd * data.comVelocity;
                EXPECT_LT((cmd[0].head<3>() - a).norm(), 1e-12);
            }
            // The floating base is unactuated; the torque is the operational-space one.
            EXPECT_EQ(out.tau.head<6>().norm(), 0.0);
            EXPECT_EQ((out.tau - c.operationalSpace().torque()).norm(), 0.0);
        }
        EXPECT_EQ(c.stageTimes().calls, N + 8);
    }
}

TEST(BalanceController, CompatibleTasksGiveTheSameTorqueInAnyOrder) {
    NM_REQUIRE_BALANCE_MODEL(model);
    BalanceControllerSettings s = settingsFor(*model, 1000.0);
    s.delay = 0.0;
    Data data(*model);
    Eigen::VectorXd q = model->defaultQ(), u = Eigen::VectorXd::Zero(model->nu());
    q[model->coordinateIndex("knee_angle_l")] = -0.8;
    setState(*model, data, q, u);
    ControllerInput in{0.0, model.get(), &data, &q, &u, nullptr};
    Eigen::VectorXd tau[2];
    const std::vector<int> orders[2] = {{0, 1, 2}, {2, 1, 0}};
    for (int o = 0; o < 2; ++o) {
        s.priority = orders[o];
        BalanceController c(model, s);
        ControllerOutput out{Eigen::VectorXd::Zero(model->nu()), Eigen::VectorXd()};
        c.compute(in, out);
        tau[o] = out.tau;
        // 9 compatible task coordinates on 13 actuated DoF: each task at its acceleration.
        for (int t = 0; t < 3; ++t) EXPECT_EQ(c.operationalSpace().recursion().rank(t), 3);
    }
    EXPECT_LT((tau[0] - tau[1]).norm(), 1e-8 * tau[0].norm());
    EXPECT_GT(tau[0].norm(), 1.0);
    BalanceController c(model, s);
    EXPECT_THROW(c.setPriorityOrder({0, 0, 1}), std::invalid_argument);
    // A CoM target that follows the support: comReference + the support centroid's
    // displacement since the first tick, horizontal components only.
    s.comFollowsSupport = true;
    BalanceController f(model, s);
    ControllerOutput out{Eigen::VectorXd::Zero(model->nu()), Eigen::VectorXd()};
    f.compute(in, out);
    EXPECT_EQ((f.references().head<3>() - s.comReference).norm(), 0.0);
    auto centroid = [&](const Data& d) {
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (const auto& p : s.supportPoints)
            c += calcStationPosition(*model, d, p.body, p.station);
        return Eigen::Vector3d(c / static_cast<double>(s.supportPoints.size()));
    };
    const Eigen::Vector3d c0 = centroid(data);
    Eigen::VectorXd q2 = q;
    q2[model->coordinateIndex("pelvis_tx")] += 0.05;
    q2[model->coordinateIndex("pelvis_tz")] -= 0.02;
    q2[model->coordinateIndex("pelvis_ty")] += 0.01;
    setState(*model, data, q2, u);
    ControllerInput in2{0.001, model.get(), &data, &q2, &u, nullptr};
    f.compute(in2, out);
    const Eigen::Vector3d dc = centroid(data) - c0;
    EXPECT_NEAR(f.references()[0], s.comReference[0] + dc[0], 1e-14);
    EXPECT_NEAR(f.references()[1], s.comReference[1], 0.0);
    EXPECT_NEAR(f.references()[2], s.comReference[2] + dc[2], 1e-14);
    EXPECT_NEAR(dc[0], 0.05, 1e-12);
    s.swingBody = 999;
    EXPECT_THROW(BalanceController(model, s), std::out_of_range);
    s = settingsFor(*model, 333.0);
    EXPECT_THROW(BalanceController(model, s), std::invalid_argument);  // 60 ms not whole
}

TEST(BalanceController, CoMTargetFollowsASupportStepAsACriticallyDampedSystem) {
    // A 5 cm step of the support (the whole model shifted along ground x at rest) with
    // comFollowTime T: the target offset is the discrete critically damped follower, within
    // O(dt) of the continuous step response d (1 - (1 + w t) e^(-w t)), w = 1/T, and its rate
    // within O(dt) of d w^2 t e^(-w t); reset() starts it again.
    NM_REQUIRE_BALANCE_MODEL(model);
    BalanceControllerSettings s = settingsFor(*model, 1000.0);
    s.delay = 0.0;
    s.comFollowsSupport = true;
    s.comFollowTime = 0.5;
    Data data(*model);
    Eigen::VectorXd q = model->defaultQ(), u = Eigen::VectorXd::Zero(model->nu());
    setState(*model, data, q, u);
    BalanceController c(model, s);
    ControllerOutput out{Eigen::VectorXd::Zero(model->nu()), Eigen::VectorXd()};
    ControllerInput in{0.0, model.get(), &data, &q, &u, nullptr};
    c.compute(in, out);  // first tick: the support centroid's start
    EXPECT_EQ(c.references()[0], s.comReference[0]);
    const double d = 0.05, w = 1.0 / s.comFollowTime, dt = 1e-3;
    Eigen::VectorXd q2 = q;
    q2[model->coordinateIndex("pelvis_tx")] += d;
    setState(*model, data, q2, u);
    double worst = 0, worstRate = 0;
    for (int k = 1; k <= 3000; ++k) {
        ControllerInput ink{k * dt, model.get(), &data, &q2, &u, nullptr};
        c.compute(ink, out);
        const double t = k * dt;
        const double f = d * (1.0 - (1.0 + w * t) * std::exp(-w * t));
        const double fd = d * w * w * t * std::exp(-w * t);
        worst = std::max(worst, std::abs(c.references()[0] - s.comReference[0] - f));
        worstRate = std::max(worstRate, std::abs(c.referenceRates()[0] - fd));
        EXPECT_NEAR(c.references()[2], s.comReference[2], 1e-12);
    }
    EXPECT_LT(worst, 2.0 * w * dt * d);                          // 2e-4 m
    EXPECT_LT(worstRate, 2.0 * w * dt * d * w);                  // 4e-4 m/s
    EXPECT_GT(c.references()[0] - s.comReference[0], 0.98 * d);  // 98.3% at t = 6 T
    // reset(): the next tick is a new start.
    c.reset();
    c.compute(in, out);
    EXPECT_EQ(c.references()[0], s.comReference[0]);
    s.comFollowTime = -0.1;
    EXPECT_THROW(BalanceController(model, s), std::invalid_argument);
}

TEST(BalanceController, DemandedCentreOfPressureIsUnderTheCoMInStaticEquilibrium) {
    // At rest with every task and the full posture task asking zero acceleration (gains zero),
    // qdd = 0, so the support forces balance gravity alone (statics): sum f = m |g| up and
    // sum (p - c) x f = 0 about the mass centre c. Their force-weighted CoP then sits under c up
    // to the moment of the horizontal components, x_cop - c_x = sum f_x (y - c_y) / F_y (and
    // likewise in z), which is tiny for a level foot (< 1 mm) and exact for any tilt. Support
    // points moved 0.4 m ahead of the foot put the CoM behind them all: negative margin.
    NM_REQUIRE_BALANCE_MODEL(model);
    BalanceControllerSettings s0 = settingsFor(*model, 1000.0);
    s0.delay = 0.0;
    s0.gains = PidGains{0.0, 0.0, 0.0, 0.05};
    s0.postureReference = model->defaultQ();
    s0.postureKp = s0.postureKd = 0.0;
    Data data(*model);
    const Eigen::VectorXd u = Eigen::VectorXd::Zero(model->nu());
    for (double tilt : {0.0, 0.15, -0.15}) {
        for (double ahead : {0.0, 0.4}) {
            BalanceControllerSettings s = s0;
            for (auto& p : s.supportPoints) p.station[0] += ahead;
            // The support foot tilted by the ankle (the rest of the model as it is).
            Eigen::VectorXd q = model->defaultQ();
            q[model->coordinateIndex("knee_angle_l")] = -0.8;
            q[model->coordinateIndex("ankle_angle_r")] = tilt;
            setState(*model, data, q, u);
            BalanceController c(model, s);
            ControllerOutput out{Eigen::VectorXd::Zero(model->nu()), Eigen::VectorXd()};
            ControllerInput in{0.0, model.get(), &data, &q, &u, nullptr};
            c.compute(in, out);
            EXPECT_LT(c.operationalSpace().accelerations().norm(), 1e-8) << tilt;
            computeCenterOfMass(*model, data, false);
            const Eigen::Vector3d com = data.com;
            const Eigen::VectorXd& f = c.operationalSpace().contactForces();
            Eigen::Vector3d F = Eigen::Vector3d::Zero(), Mc = Eigen::Vector3d::Zero();
            double mx = 0, mz = 0, lo = 1e9, hi = -1e9, zlo = 1e9, zhi = -1e9;
            for (size_t k = 0; k < s.supportPoints.size(); ++k) {
                const Eigen::Vector3d x = calcStationPosition(*model, data, s.supportPoints[k].body,
                                                              s.supportPoints[k].station);
                const Eigen::Vector3d fk = f.segment<3>(3 * k);
                F += fk;
                Mc += (x - com).cross(fk);
                mx += fk[0] * (x[1] - com[1]);
                mz += fk[2] * (x[1] - com[1]);
                lo = std::min(lo, x[0]), hi = std::max(hi, x[0]);
                zlo = std::min(zlo, x[2]), zhi = std::max(zhi, x[2]);
            }
            const double W = model->totalMass() * model->gravity().norm();
            EXPECT_LT((F - Eigen::Vector3d(0, W, 0)).norm(), 1e-8 * W) << tilt;
            EXPECT_LT(Mc.norm(), 1e-8 * W) << tilt;
            EXPECT_NEAR(c.copDemand()[0] - com[0], mx / F[1], 1e-10) << tilt;
            EXPECT_NEAR(c.copDemand()[1] - com[2], mz / F[1], 1e-10) << tilt;
            if (tilt == 0.0 && ahead == 0.0) {
                EXPECT_NEAR(c.copDemand()[0], com[0], 1e-3);
                EXPECT_NEAR(c.copDemand()[1], com[2], 1e-3);
            }
            const double px = c.copDemand()[0], pz = c.copDemand()[1];
            EXPECT_NEAR(c.copMargin(), std::min({px - lo, hi - px, pz - zlo, zhi - pz}), 1e-14);
            if (ahead > 0) EXPECT_LT(c.copMargin(), -0.1) << tilt;
            // The recorded signals carry them.
            Eigen::VectorXd sig(c.signalNames().size());
            c.signals(sig);
            ASSERT_EQ(c.signalNames()[27], "cop_demand_x");
            EXPECT_EQ(sig[27], px);
            EXPECT_EQ(sig[28], pz);
            EXPECT_EQ(sig[29], c.copMargin());
        }
    }
}

TEST(BalanceController, ComputesWithItsOwnModelOnAnotherPlant) {
    // A controller built for the model, run on a plant with every mass and inertia 1.2 times
    // (scaleModel), at rest with every task asking zero acceleration (as the statics test above):
    // its support forces carry its own model's weight W, not the plant's 1.2 W, and its torques
    // are 1/1.2 those of the controller built for the plant (the rigid-body dynamics scale with
    // a uniform mass factor: M, g and the support-consistent forces by 1.2, the projections not
    // at all). On a second instance of the same model it gives the first's torques to the bit.
    NM_REQUIRE_BALANCE_MODEL(model);
    ScaleFactors heavier;
    heavier.mass = 1.2;
    const ModelPtr plant = Model::build(scaleModel(model->spec(), heavier));
    const ModelPtr twin = Model::build(model->spec());
    BalanceControllerSettings s = settingsFor(*model, 1000.0);
    s.delay = 0.0;
    s.gains = PidGains{0.0, 0.0, 0.0, 0.05};
    s.postureReference = model->defaultQ();
    s.postureKp = s.postureKd = 0.0;
    Eigen::VectorXd q = model->defaultQ();
    q[model->coordinateIndex("knee_angle_l")] = -0.8;
    const Eigen::VectorXd u = Eigen::VectorXd::Zero(model->nu());
    auto torque = [&](const ModelPtr& built, const ModelPtr& simulated, Eigen::Vector3d& F) {
        Data data(*simulated);
        setState(*simulated, data, q, u);
        BalanceController c(built, s);
        c.initialize(*simulated);
        ControllerOutput out{Eigen::VectorXd::Zero(model->nu()), Eigen::VectorXd()};
        ControllerInput in{0.0, simulated.get(), &data, &q, &u, nullptr};
        c.compute(in, out);
        const Eigen::VectorXd& f = c.operationalSpace().contactForces();
        F.setZero();
        for (size_t k = 0; k < s.supportPoints.size(); ++k) F += f.segment<3>(3 * k);
        return Eigen::VectorXd(out.tau);
    };
    Eigen::Vector3d fOwn, fPlant, fSame, fTwin;
    const Eigen::VectorXd tauOwn = torque(model, plant, fOwn);
    const Eigen::VectorXd tauPlant = torque(plant, plant, fPlant);
    const Eigen::VectorXd tauSame = torque(model, model, fSame);
    const Eigen::VectorXd tauTwin = torque(model, twin, fTwin);
    const double W = model->totalMass() * model->gravity().norm();
    EXPECT_NEAR(plant->totalMass(), 1.2 * model->totalMass(), 1e-12 * model->totalMass());
    EXPECT_LT((fOwn - Eigen::Vector3d(0, W, 0)).norm(), 1e-8 * W);
    EXPECT_LT((fPlant - Eigen::Vector3d(0, 1.2 * W, 0)).norm(), 1e-8 * W);
    ASSERT_GT(tauPlant.norm(), 1.0);
    EXPECT_LT((1.2 * tauOwn - tauPlant).norm(), 1e-9 * tauPlant.norm());
    EXPECT_EQ(tauTwin, tauSame);
    EXPECT_EQ(tauOwn, tauSame);
    // A plant with other coordinates is refused by name and count.
    const ModelPtr fewer = Model::build(lockCoordinates(model->spec(), {"lumbar_rotation"}, {0}));
    BalanceController c(model, s);
    try {
        c.initialize(*fewer);
        ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("nq = 19, nu = 19"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("the simulated one has nq = 18"), std::string::npos)
            << e.what();
    }
}

TEST(BalanceController, StepWithStaticOptimizationOfTheMusclesDoesNotAllocate) {
    // The whole control step (references, PIDs, delay, prioritized support-consistent torques,
    // static optimization of gait2392's 92 muscles with rigid-tendon physiology and reserves)
    // at 100 states near the standing pose: every SO feasible, no heap allocation; also with the
    // capture-point law and the support's friction limits (which these three points, not under
    // the CoM, make bind at every step).
    NM_REQUIRE_BALANCE_MODEL(model);
    for (bool limits : {false, true}) {
        BalanceControllerSettings s = settingsFor(*model, 1000.0);
        s.supportLimits = limits;
        s.capturePointGain = limits ? 1.5 : 0.0;
        s.surrogate.setZero();
        s.postureReference = model->defaultQ();
        s.postureKp = 100;
        s.postureKd = 20;
        const std::vector<MuscleSpec> specs = readMuscles(model->spec());
        std::vector<PathSpec> paths;
        std::vector<std::string> names;
        for (const MuscleSpec& m : specs) paths.push_back(m.path), names.push_back(m.name);
        const PathSet ps(*model, paths, names);
        const int nm = static_cast<int>(specs.size());
        std::vector<int> rows(nm), reserves;
        Eigen::VectorXd fmax(nm);
        for (int j = 0; j < nm; ++j) rows[j] = j, fmax[j] = specs[j].maxIsometricForce;
        for (int c = 6; c < model->nu(); ++c) reserves.push_back(c);
        auto alloc = std::make_shared<StaticOptimizationAllocation>(
            model, ps, rows, fmax, InextensibleTendonForce(specs), reserves, 1.0);
        BalanceController c(model, s, alloc);
        Data data(*model);
        ControllerOutput out{Eigen::VectorXd::Zero(model->nu()), Eigen::VectorXd::Zero(nm)};
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> d(-0.01, 0.01);
        Eigen::VectorXd q = model->defaultQ(), u = Eigen::VectorXd::Zero(model->nu());
        long allocations = 0;
        for (int k = 0; k < 110; ++k) {
            q = model->defaultQ();
            for (int i = 0; i < q.size(); ++i) q[i] += d(rng), u[i] = d(rng);
            setState(*model, data, q, u);
            ControllerInput in{k * 1e-3, model.get(), &data, &q, &u, nullptr};
            if (k >= 10) test::startAllocationCount();  // after warm-up
            c.compute(in, out);
            if (k >= 10) allocations += test::stopAllocationCount();
            ASSERT_EQ(alloc->lastReport().status, BoundedQPResult::Status::Optimal) << "step " << k;
            if (limits) {
                ASSERT_TRUE(c.supportLimited()) << "step " << k;
                ASSERT_EQ(c.supportLimits()->result().status, BoundedQPResult::Status::Optimal);
                EXPECT_GE(c.copMargin(), -1e-9) << "step " << k;  // demand inside the points
            }
        }
        EXPECT_EQ(alloc->failures(), 0);
        EXPECT_EQ(allocations, 0) << (limits ? "with" : "without") << " support limits";
        EXPECT_LT(alloc->maxResidual(), 1e-6);
    }
    // The counter sees allocations at all.
    test::startAllocationCount();
    {
        Eigen::VectorXd probe = Eigen::VectorXd::Ones(50);
        EXPECT_EQ(probe.sum(), 50.0);
    }
    EXPECT_GE(test::stopAllocationCount(), 1);
}

TEST(BalanceController, CapturePointLawGivesTheLinearInvertedPendulumAcceleration) {
    // At rest with no delay the capture point is the CoM c, so the law's CoP is p = c - k (r -
    // c) / w and the command w^2 (c - clamp(p)): inside the support box that is w k (r - c),
    // the capture point driven to the target at rate k (Englsberger et al. 2011); outside it the
    // CoP stops at the box shrunk by the margin. w = sqrt(|g| / h), h the CoM height above the
    // support points' centroid.
    NM_REQUIRE_BALANCE_MODEL(model);
    BalanceControllerSettings s = settingsFor(*model, 1000.0);
    s.delay = 0.0;
    s.capturePointGain = 2.0;
    s.capturePointCopMargin = s.capturePointToeMargin = s.capturePointLateralMargin = 0.01;
    Data data(*model);
    const RestPose rest = restPose(*model, s, data);
    const Eigen::VectorXd &q = rest.q, &u = rest.u;
    const Eigen::Vector3d &c = rest.com, &lo = rest.lo, &hi = rest.hi, &cs = rest.centroid;
    const double w = std::sqrt(model->gravity().norm() / (c[1] - cs[1])), k = 2.0;
    // Targets 1 and 2 cm behind the CoM in x (the CoM is near these points' heel, so the law's
    // CoP is ahead of it, inside); in z the law's CoP lies beyond the foot (the CoM is over the
    // midline, the right foot 8 cm to its side), so it is clamped there.
    for (double dx : {-0.01, -0.02}) {
        s.comReference = c + Eigen::Vector3d(dx, 0.0, 0.0);
        BalanceController ctrl(model, s);
        ControllerOutput out{Eigen::VectorXd::Zero(model->nu()), Eigen::VectorXd()};
        ControllerInput in{0.0, model.get(), &data, &q, &u, nullptr};
        ctrl.compute(in, out);
        const double px = c[0] - k * dx / w;
        ASSERT_GT(px, lo[0] + 0.01);
        ASSERT_LT(px, hi[0] - 0.01);
        EXPECT_NEAR(ctrl.commandedAccelerations()[0], w * k * dx, 1e-12);
        const double pz = std::clamp(c[2], lo[2] + 0.01, hi[2] - 0.01);
        ASSERT_NE(pz, c[2]);
        EXPECT_NEAR(ctrl.commandedAccelerations()[2], w * w * (c[2] - pz), 1e-12);
        // The vertical CoM and the other tasks keep their PIDs (the same as without the law).
        BalanceControllerSettings s2 = s;
        s2.capturePointGain = 0.0;
        BalanceController pid(model, s2);
        pid.compute(in, out);
        EXPECT_EQ(ctrl.commandedAccelerations()[1], pid.commandedAccelerations()[1]);
        EXPECT_EQ(ctrl.commandedAccelerations().tail<6>(), pid.commandedAccelerations().tail<6>());
    }
    s.capturePointCopMargin = -0.01;
    EXPECT_THROW(BalanceController(model, s), std::invalid_argument);
    s.capturePointCopMargin = 0.01;
    s.capturePointToeMargin = -0.01;
    EXPECT_THROW(BalanceController(model, s), std::invalid_argument);
    s.capturePointToeMargin = 0.01;
    s.capturePointLateralMargin = std::nan("");
    EXPECT_THROW(BalanceController(model, s), std::invalid_argument);
}

TEST(BalanceController, CapturePointLawStopsAtTheHeelToeAndLateralMargins) {
    // Targets far ahead of and far behind the CoM put the law's CoP beyond the support box: it
    // stops capturePointCopMargin inside the heel side (-x), capturePointToeMargin inside the toe
    // side (+x) and capturePointLateralMargin inside either side across the foot (z), and the
    // command is w^2 (c - p) there (at rest, no delay).
    NM_REQUIRE_BALANCE_MODEL(model);
    BalanceControllerSettings s = settingsFor(*model, 1000.0);
    s.delay = 0.0;
    s.capturePointGain = 2.0;
    s.capturePointCopMargin = 0.01;
    s.capturePointToeMargin = 0.03;
    s.capturePointLateralMargin = 0.025;
    Data data(*model);
    const RestPose rest = restPose(*model, s, data);
    const Eigen::VectorXd &q = rest.q, &u = rest.u;
    const Eigen::Vector3d &c = rest.com, &lo = rest.lo, &hi = rest.hi, &cs = rest.centroid;
    ASSERT_GT(hi[0] - lo[0], 0.04 + 1e-3);
    ASSERT_GT(hi[2] - lo[2], 0.05 + 1e-3);
    const double w2 = model->gravity().norm() / (c[1] - cs[1]);
    // (target offset, the CoP where the law stops) per axis: ahead -> CoP behind -> the heel.
    const struct {
        int axis;
        double offset, stop;
    } cases[] = {{0, 0.5, lo[0] + 0.01},
                 {0, -0.5, hi[0] - 0.03},
                 {2, 0.5, lo[2] + 0.025},
                 {2, -0.5, hi[2] - 0.025}};
    for (const auto& k : cases) {
        Eigen::Vector3d r = c;
        r[k.axis] += k.offset;
        s.comReference = r;
        BalanceController ctrl(model, s);
        ControllerOutput out{Eigen::VectorXd::Zero(model->nu()), Eigen::VectorXd()};
        ControllerInput in{0.0, model.get(), &data, &q, &u, nullptr};
        ctrl.compute(in, out);
        EXPECT_NEAR(ctrl.commandedAccelerations()[k.axis], w2 * (c[k.axis] - k.stop), 1e-12)
            << "axis " << k.axis << ", target offset " << k.offset;
    }
}
