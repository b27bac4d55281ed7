// Tests of the unilateral friction limits on a support-consistent solution
// (control/support_wrench_limits.cpp) on the 19-DoF balance model standing on three right-foot
// points: against the equations of motion (inverse dynamics with the new forces gives the new
// torques, zero on the pelvis), the still contact points, the pyramids, and optimality checked
// by feasible perturbations of the programme's own cost written out from its definition.
#include <gtest/gtest.h>

#include <random>

#include "../allocation_counter.hpp"
#include "control_fixtures.hpp"
#include "neuromech/control/com_task.hpp"
#include "neuromech/control/station_task.hpp"
#include "neuromech/control/support_wrench_limits.hpp"
#include "neuromech/multibody/kinematics.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

struct Fixture {
    ModelPtr model;
    std::vector<ContactPoint> contacts;
    std::unique_ptr<ComTask> com;
    std::unique_ptr<StationTask> swing, torso;
    std::vector<Task*> tasks;
    std::unique_ptr<SupportConsistentControl> osc;
    // Three points on the right calcaneus's sole around the CoM's vertical at pose q: a heel 10
    // cm behind, a forefoot pair 8 cm ahead, 4 cm to each side (the foot frame is level there).
    Fixture(ModelPtr m, const Eigen::VectorXd& q) : model(std::move(m)) {
        const Model& mm = *model;
        const int foot = mm.bodyIndex("calcn_r");
        Data d(mm);
        setPosition(mm, d, q);
        computeCenterOfMass(mm, d, false);
        const Eigen::Isometry3d X = calcBodyTransform(mm, d, foot);
        Eigen::Vector3d c = X.inverse() * d.com;
        c[1] = -0.01;  // on the sole (the foot is level in the default pose)
        for (const Eigen::Vector3d& o :
             {Eigen::Vector3d(-0.10, 0, 0), Eigen::Vector3d(0.08, 0, 0.04),
              Eigen::Vector3d(0.08, 0, -0.04)})
            contacts.push_back({foot, c + o});
        com = std::make_unique<ComTask>(mm);
        swing = std::make_unique<StationTask>(mm, mm.bodyIndex("calcn_l"), Eigen::Vector3d::Zero());
        torso =
            std::make_unique<StationTask>(mm, mm.bodyIndex("torso"), Eigen::Vector3d(0, 0.3, 0));
        tasks = {com.get(), swing.get(), torso.get()};
        osc = std::make_unique<SupportConsistentControl>(mm, contacts, std::vector<int>{3, 3, 3},
                                                         floatingBaseDofs(mm));
    }
};

SupportWrenchLimitSettings limitSettings() {
    SupportWrenchLimitSettings s;
    s.friction = 0.6;
    s.minLoad = 10.0;
    s.taskWeights = {1e4, 1e2, 1.0};
    return s;
}

// The standing pose with the left knee bent (the swing foot up), at rest.
Eigen::VectorXd standingPose(const Model& model) {
    Eigen::VectorXd q = model.defaultQ();
    q[model.coordinateIndex("knee_angle_l")] = -0.8;
    return q;
}

}  // namespace

TEST(SupportWrenchLimits, AFeasibleSolutionIsLeftAsItIs) {
    // At rest with zero task accelerations the support carries the weight under the CoM: every
    // point pushes, nothing to limit, and the output is the controller's bit for bit.
    NM_REQUIRE_BALANCE_MODEL(model);
    Fixture f(model, standingPose(*model));
    Data data(*model);
    setState(*model, data, standingPose(*model), Eigen::VectorXd::Zero(model->nu()));
    const std::vector<Eigen::VectorXd> xdd(3, Eigen::Vector3d::Zero());
    f.osc->compute(*model, data, f.tasks, xdd);
    SupportWrenchLimitSettings s = limitSettings();
    s.minLoad = 0.0;
    SupportWrenchLimits lim(*model, 3, 3, floatingBaseDofs(*model), s);
    ASSERT_TRUE(lim.withinLimits(f.osc->contactForces())) << f.osc->contactForces().transpose();
    lim.compute(*model, data, *f.osc, f.tasks);
    EXPECT_FALSE(lim.limited());
    EXPECT_EQ(lim.torque(), f.osc->torque());
    EXPECT_EQ(lim.contactForces(), f.osc->contactForces());
    EXPECT_EQ(lim.accelerations(), f.osc->accelerations());
    EXPECT_EQ(lim.taskCost(), 0.0);
}

TEST(SupportWrenchLimits, ALeaningDemandIsCarriedByPushingPointsWithinFriction) {
    // Large horizontal CoM accelerations (3-6 m/s^2 and a 2 m/s^2 torso demand) ask the welded
    // foot to pull on some points and to slide: the limits must give torques that the equations
    // of motion reproduce with forces inside the pyramids, the pelvis unactuated, the foot
    // still, and no feasible change of lower cost.
    NM_REQUIRE_BALANCE_MODEL(model);
    Fixture f(model, standingPose(*model));
    const Model& m = *model;
    Data data(m);
    const Eigen::VectorXd q = standingPose(m), u = Eigen::VectorXd::Zero(m.nu());
    const SupportWrenchLimitSettings s = limitSettings();
    SupportWrenchLimits lim(m, 3, 3, floatingBaseDofs(m), s);
    const double W = m.totalMass() * m.gravity().norm();
    std::mt19937 rng(61);
    std::uniform_real_distribution<double> side(-1.0, 1.0);
    int limited = 0, probes = 0;
    for (int trial = 0; trial < 6; ++trial) {
        setState(m, data, q, u);
        const double ax = (trial % 2 ? -1.0 : 1.0) * (3.0 + trial * 0.5);
        const std::vector<Eigen::VectorXd> xdd = {Eigen::Vector3d(ax, 0.0, 0.5 * side(rng)),
                                                  Eigen::Vector3d::Zero(),
                                                  Eigen::Vector3d(-2.0 * side(rng), 0.0, 0.0)};
        f.osc->compute(m, data, f.tasks, xdd);
        ASSERT_FALSE(lim.withinLimits(f.osc->contactForces())) << trial;
        if (trial > 0) test::startAllocationCount();  // after the first (warm-up)
        lim.compute(m, data, *f.osc, f.tasks);
        if (trial > 0) EXPECT_EQ(test::stopAllocationCount(), 0) << trial;
        ASSERT_TRUE(lim.limited());
        ++limited;
        ASSERT_EQ(lim.result().status, BoundedQPResult::Status::Optimal) << trial;
        const Eigen::VectorXd& qdd = lim.accelerations();
        const Eigen::VectorXd& F = lim.contactForces();
        // Pyramids and least loads.
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d fk = F.segment<3>(3 * k);
            EXPECT_GE(fk[1], s.minLoad - 1e-9 * W) << trial << " point " << k;
            EXPECT_LE(std::abs(fk[0]) + std::abs(fk[2]), s.friction * fk[1] + 1e-9 * W) << trial;
        }
        EXPECT_TRUE(lim.withinLimits(F, 1e-9 * W));
        // Inverse dynamics with the new forces on the points gives the new torques; pelvis zero.
        BodyForces B = BodyForces::Zero(m.numBodies(), 6);
        for (int k = 0; k < 3; ++k) {
            const ContactPoint& c = f.contacts[k];
            addPointForce(m, data, B, c.body, c.station, F.segment<3>(3 * k));
            Eigen::MatrixXd J;
            calcStationJacobian(m, data, c.body, c.station, J);
            const Eigen::Vector3d a = J * qdd + calcStationJdotU(m, data, c.body, c.station);
            EXPECT_LT(a.cwiseAbs().maxCoeff(), 1e-9) << trial << " contact point " << k;
        }
        computeInverseDynamics(m, data, qdd, &B);
        const double scale = std::max(1.0, data.tau.cwiseAbs().maxCoeff());
        EXPECT_LT((data.tau - lim.torque()).cwiseAbs().maxCoeff() / scale, 1e-8) << trial;
        for (int i : floatingBaseDofs(m)) {
            EXPECT_EQ(lim.torque()[i], 0.0);
            EXPECT_LT(std::abs(data.tau[i]) / scale, 1e-8) << trial << " pelvis dof " << i;
        }
        // The CoM acceleration follows from the forces (Newton): m (cdd - g) = sum F.
        Eigen::Vector3d Fs = Eigen::Vector3d::Zero();
        for (int k = 0; k < 3; ++k) Fs += F.segment<3>(3 * k);
        const Eigen::Vector3d cdd = f.com->jacobian() * qdd + f.com->jdotU();
        EXPECT_LT((m.totalMass() * (cdd - m.gravity()) - Fs).norm(), 1e-7 * W) << trial;

        // Optimality: the cost written from its definition does not decrease along feasible
        // directions (d qdd in the null space of the contact Jacobian, d beta >= 0 where beta is
        // at its bound, the unactuated rows of the equations of motion kept).
        const Eigen::VectorXd dq0 = qdd - f.osc->accelerations();
        const Eigen::VectorXd beta0 = lim.edgeForces();
        const Eigen::MatrixXd M = data.M;
        auto cost = [&](const Eigen::VectorXd& dq, const Eigen::VectorXd& beta) {
            double c = s.inertiaWeight * dq.dot(M * dq) + s.forceWeight * beta.squaredNorm();
            for (int t = 0; t < 3; ++t)
                c += s.taskWeights[t] * (f.tasks[t]->jacobian() * dq).squaredNorm();
            return c;
        };
        const double c0 = cost(dq0, beta0);
        EXPECT_NEAR(lim.taskCost(),
                    c0 - s.inertiaWeight * dq0.dot(M * dq0) - s.forceWeight * beta0.squaredNorm(),
                    1e-7 * std::max(1.0, c0));
        Eigen::MatrixXd Js(9, m.nu()), J;
        for (int k = 0; k < 3; ++k) {
            calcStationJacobian(m, data, f.contacts[k].body, f.contacts[k].station, J);
            Js.middleRows(3 * k, 3) = J;
        }
        const Eigen::MatrixXd Nb = Js.fullPivLu().kernel();  // nu x (nu - 6)
        const std::vector<int> pel = floatingBaseDofs(m);
        Eigen::MatrixXd MuNb(6, Nb.cols()), JsuG(6, 12);
        Eigen::Matrix<double, 3, 4> G;
        G << s.friction, -s.friction, 0, 0, 1, 1, 1, 1, 0, 0, s.friction, -s.friction;
        for (int r = 0; r < 6; ++r) {
            MuNb.row(r) = M.row(pel[r]) * Nb;
            for (int k = 0; k < 3; ++k)
                JsuG.block(r, 4 * k, 1, 4) = Js.block(3 * k, pel[r], 3, 1).transpose() * G;
        }
        const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(MuNb);
        const Eigen::MatrixXd NullMu = MuNb.fullPivLu().kernel();
        for (int probe = 0; probe < 20; ++probe) {
            Eigen::VectorXd db(12);
            for (int j = 0; j < 12; ++j) {
                db[j] = side(rng);
                if (beta0[j] < s.minLoad / 4.0 + 1e-6 * W) db[j] = std::abs(db[j]);
            }
            Eigen::VectorXd a = cod.solve(JsuG * db);
            a += NullMu * Eigen::VectorXd::NullaryExpr(NullMu.cols(), [&] { return side(rng); });
            const Eigen::VectorXd dd = Nb * a;
            ASSERT_LT((MuNb * a - JsuG * db).norm(), 1e-8 * std::max(1.0, (JsuG * db).norm()));
            for (double t : {1e-3, 1e-2}) {
                const Eigen::VectorXd b1 = beta0 + t * db;
                if (b1.minCoeff() < s.minLoad / 4.0) continue;
                ++probes;
                EXPECT_GE(cost(dq0 + t * dd, b1), c0 - 1e-7 * std::max(1.0, c0))
                    << trial << " probe " << probe << " t " << t;
            }
        }
    }
    EXPECT_EQ(limited, 6);
    EXPECT_GT(probes, 60);  // of 240 (steps that would leave the bounds are not taken)
}

TEST(SupportWrenchLimits, RejectsBadSettingsNamingThem) {
    NM_REQUIRE_BALANCE_MODEL(model);
    const std::vector<int> pel = floatingBaseDofs(*model);
    auto make = [&](SupportWrenchLimitSettings s) {
        SupportWrenchLimits l(*model, 3, 3, pel, std::move(s));
    };
    SupportWrenchLimitSettings s = limitSettings();
    s.friction = 0.0;
    EXPECT_THROW(make(s), std::invalid_argument);
    s = limitSettings();
    s.minLoad = -1.0;
    EXPECT_THROW(make(s), std::invalid_argument);
    s = limitSettings();
    s.taskWeights = {1.0, 2.0};
    try {
        make(s);
        FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("2 task weights for 3 tasks"), std::string::npos)
            << e.what();
    }
    SupportWrenchLimits ok(*model, 3, 3, pel, limitSettings());
    EXPECT_THROW(ok.setTaskWeight(3, 1.0), std::out_of_range);
    EXPECT_THROW(ok.setTaskWeight(0, -1.0), std::invalid_argument);
    EXPECT_THROW(SupportWrenchLimits(*model, 3, 3, {0, 99}, limitSettings()), std::out_of_range);
}
