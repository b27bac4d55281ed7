// Tests of the support-consistent control (control/support_consistent.cpp; Sentis 2007, Sentis,
// Park & Khatib 2010) on the 19- and 23-DoF gait2392 at seeded random states: zero contact-point
// accelerations, zero pelvis actuation (checked by inverse dynamics with the contact forces),
// exact tracking of feasible tasks, priority order when not feasible, projector identities.
#include "control_fixtures.hpp"
#include "neuromech/control/com_task.hpp"
#include "neuromech/control/orientation_task.hpp"
#include "neuromech/control/posture_task.hpp"
#include "neuromech/control/station_task.hpp"
#include "neuromech/control/support_consistent.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {

std::vector<ContactPoint> feet(const Model& model, bool left, bool right) {
    std::vector<ContactPoint> c;
    for (const char* name : {"calcn_r", "calcn_l"}) {
        const bool isRight = std::string(name) == "calcn_r";
        if ((isRight && !right) || (!isRight && !left)) continue;
        for (const Eigen::Vector3d& p : footPoints()) c.push_back({model.bodyIndex(name), p});
    }
    return c;
}

// The balance controller's three tasks: CoM, swing-foot (calcn_l mass centre) station, torso
// orientation; `all` points at them in that order.
struct BalanceTasks {
    ComTask com;
    StationTask swing;
    OrientationTask torso;
    std::vector<Task*> all;
    explicit BalanceTasks(const Model& model)
        : com(model),
          swing(model, model.bodyIndex("calcn_l"),
                model.bodyMassCenter(model.bodyIndex("calcn_l"))),
          torso(model, model.bodyIndex("torso")),
          all{&com, &swing, &torso} {}
    BalanceTasks(const BalanceTasks&) = delete;
    BalanceTasks& operator=(const BalanceTasks&) = delete;
};

// Speeds at which the contact points are at rest (Js u = 0), as when they stand on the ground:
// the projection of random speeds onto the null space of Js.
Eigen::VectorXd restingSpeeds(const Model& model, const Eigen::VectorXd& q,
                              const std::vector<ContactPoint>& contacts, std::mt19937& rng) {
    Data d(model);
    setPosition(model, d, q);
    Eigen::MatrixXd Js(3 * contacts.size(), model.nu()), J;
    for (size_t i = 0; i < contacts.size(); ++i) {
        calcStationJacobian(model, d, contacts[i].body, contacts[i].station, J);
        Js.middleRows(3 * i, 3) = J;
    }
    const Eigen::VectorXd u = randomVector(model.nu(), rng);
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Js);
    const Eigen::VectorXd r = u - cod.solve(Js * u);
    EXPECT_LT((Js * r).cwiseAbs().maxCoeff(), 1e-12);
    return r;
}

// Checks the physics of the step: contact points still, pelvis unactuated (inverse dynamics with
// the contact forces gives the controller's torque, zero on the pelvis), tasks tracked. With
// `pointAcc`, the contact points' accelerations are those instead of zero.
void expectSupportConsistent(const Model& model, Data& data, const SupportConsistentControl& ctrl,
                             const std::vector<ContactPoint>& contacts,
                             const std::vector<Task*>& tasks,
                             const std::vector<Eigen::VectorXd>& xdd, int exactTasks,
                             const std::string& what,
                             const std::vector<Eigen::Vector3d>* pointAcc = nullptr) {
    const Eigen::VectorXd& qdd = ctrl.accelerations();
    BodyForces F = BodyForces::Zero(model.numBodies(), 6);
    for (size_t i = 0; i < contacts.size(); ++i) {
        const ContactPoint& c = contacts[i];
        Eigen::MatrixXd J;
        calcStationJacobian(model, data, c.body, c.station, J);
        Eigen::Vector3d a = J * qdd + calcStationJdotU(model, data, c.body, c.station);
        if (pointAcc) a -= (*pointAcc)[i];
        EXPECT_LT(a.cwiseAbs().maxCoeff(), 1e-9) << what << " contact point " << i;
        addPointForce(model, data, F, c.body, c.station, ctrl.contactForces().segment<3>(3 * i));
    }
    computeInverseDynamics(model, data, qdd, &F);  // tau = M qdd + b + g - Js^T Fs
    const double scale = std::max(1.0, data.tau.cwiseAbs().maxCoeff());
    EXPECT_LT((data.tau - ctrl.torque()).cwiseAbs().maxCoeff() / scale, 1e-9) << what;
    for (int k : floatingBaseDofs(model)) {
        EXPECT_EQ(ctrl.torque()[k], 0.0) << what;
        EXPECT_LT(std::abs(data.tau[k]) / scale, 1e-9) << what << " pelvis dof " << k;
    }
    for (int t = 0; t < exactTasks; ++t) {
        const int tt = ctrl.priorityOrder()[t];
        const Eigen::VectorXd a = tasks[tt]->jacobian() * qdd + tasks[tt]->jdotU();
        EXPECT_LT((a - xdd[tt]).cwiseAbs().maxCoeff(), 1e-9) << what << " task " << tt;
    }
}

}  // namespace

TEST(SupportConsistentControl, SingleSupportThreeTasksOnTheBalanceModel) {
    NM_REQUIRE_BALANCE_MODEL(red);
    NM_REQUIRE_MODEL(full, kGait2392);
    std::mt19937 rng(51);
    for (const ModelPtr& mp : {red, full}) {
        const Model& model = *mp;
        Data data(model);
        BalanceTasks bt(model);
        std::vector<Task*>& tasks = bt.all;
        const std::vector<ContactPoint> contacts = feet(model, false, true);
        SupportConsistentControl ctrl(model, contacts, {3, 3, 3}, floatingBaseDofs(model));
        EXPECT_EQ(static_cast<int>(ctrl.actuated().size()), model.nu() - 6);
        for (int trial = 0; trial < 3; ++trial) {
            const Eigen::VectorXd q = randomPose(model, rng);
            setState(model, data, q, restingSpeeds(model, q, contacts, rng));
            const std::vector<Eigen::VectorXd> xdd = {randomVector(3, rng), randomVector(3, rng),
                                                      randomVector(3, rng)};
            ctrl.setPriorityOrder(trial == 2 ? std::vector<int>{1, 2, 0}
                                             : std::vector<int>{0, 1, 2});
            ctrl.compute(model, data, tasks, xdd);
            EXPECT_EQ(ctrl.numContactRows(), 9);
            EXPECT_EQ(ctrl.contactRank(), 6);  // three points on one rigid foot
            const Eigen::MatrixXd& Ns = ctrl.contactNullspace();
            EXPECT_LT((Ns * Ns - Ns).cwiseAbs().maxCoeff(), 1e-9);
            EXPECT_LT((ctrl.contactJacobian() * Ns).cwiseAbs().maxCoeff(), 1e-9);
            const Eigen::MatrixXd Minv = denseMInv(model, data);
            const Eigen::MatrixXd phiRef = Ns * Minv * Ns.transpose();
            // Phi* is the actuated block of Ns M^-1 Ns^T.
            double err = 0;
            for (int i = 0; i < ctrl.phi().rows(); ++i)
                for (int j = 0; j < ctrl.phi().cols(); ++j)
                    err = std::max(err, std::abs(ctrl.phi()(i, j) -
                                                 phiRef(ctrl.actuated()[i], ctrl.actuated()[j])));
            EXPECT_LT(err / phiRef.cwiseAbs().maxCoeff(), 1e-9);
            expectSupportConsistent(model, data, ctrl, contacts, tasks, xdd, 3,
                                    model.name() + " single support");
        }
    }
}

TEST(SupportConsistentControl, DoubleSupportConflictingTasksFollowPriorities) {
    NM_REQUIRE_BALANCE_MODEL(red);
    const Model& model = *red;
    std::mt19937 rng(52);
    Data data(model);
    ComTask com(model);
    OrientationTask torso(model, model.bodyIndex("torso"));
    std::vector<int> legs;
    for (const char* n : {"hip_flexion_r", "knee_angle_r", "ankle_angle_r", "hip_flexion_l",
                          "knee_angle_l", "ankle_angle_l"})
        legs.push_back(model.coordinateIndex(n));
    PostureTask posture(model, legs);
    std::vector<Task*> tasks = {&com, &torso, &posture};
    const std::vector<ContactPoint> contacts = feet(model, true, true);
    SupportConsistentControl ctrl(model, contacts, {3, 3, 6}, floatingBaseDofs(model));
    const Eigen::VectorXd q = randomPose(model, rng);
    setState(model, data, q, restingSpeeds(model, q, contacts, rng));
    const std::vector<Eigen::VectorXd> xdd = {randomVector(3, rng), randomVector(3, rng),
                                              randomVector(6, rng)};
    ctrl.compute(model, data, tasks, xdd);
    EXPECT_EQ(ctrl.contactRank(), 12);
    EXPECT_EQ(ctrl.phiRank(), model.nu() - 12);  // 7 DoF left to the 13 actuators
    // CoM and torso (6 <= 7) exact; the posture (6 more) only in the remaining DoF.
    EXPECT_EQ(ctrl.recursion().rank(2), 1);
    expectSupportConsistent(model, data, ctrl, contacts, tasks, xdd, 2, "double support");
    const Eigen::VectorXd r =
        xdd[2] - (posture.jacobian() * ctrl.accelerations() + posture.jdotU());
    EXPECT_GT(r.norm(), 1e-3);
    const Eigen::MatrixXd& l2 = ctrl.recursion().lambdaInv(2);
    EXPECT_LT((l2 * r).norm() / (l2.norm() * r.norm()), 1e-10);
    // Posture first: with both feet fixed the legs and pelvis keep 4 DoF (7 minus the 3 of the
    // lumbar joint), so the 6 leg coordinates get rank 4 and their least-squares remainder.
    ctrl.setPriorityOrder({2, 0, 1});
    ctrl.compute(model, data, tasks, xdd);
    EXPECT_EQ(ctrl.recursion().rank(2), 4);
    expectSupportConsistent(model, data, ctrl, contacts, tasks, xdd, 0, "posture first");
    const Eigen::VectorXd r2 =
        xdd[2] - (posture.jacobian() * ctrl.accelerations() + posture.jdotU());
    const Eigen::MatrixXd& li = ctrl.recursion().lambdaInv(2);
    EXPECT_LT((li * r2).norm() / (li.norm() * r2.norm()), 1e-10);
    // Lifting the left foot (contacts 3..5 off): single support again.
    ctrl.setContactActive({true, true, true, false, false, false});
    ctrl.setPriorityOrder({0, 1, 2});
    ctrl.compute(model, data, tasks, xdd);
    EXPECT_EQ(ctrl.numContactRows(), 9);
    EXPECT_EQ(ctrl.contactForces().tail(9).cwiseAbs().maxCoeff(), 0.0);
    const std::vector<ContactPoint> right(contacts.begin(), contacts.begin() + 3);
    expectSupportConsistent(model, data, ctrl, right, tasks, xdd, 3, "left foot lifted");
}

TEST(SupportConsistentControl, SupportDampingBrakesTheRotatingFoot) {
    // Baumgarte's velocity stabilization per ground axis: with the support foot rotating
    // (rocking on compliant contacts) at w (the foot body's angular velocity, from its frame
    // Jacobian), damping D changes each point's acceleration by exactly alpha x (r_i - rbar),
    // alpha = -D .* w; it keeps the pelvis unactuated and the feasible tasks exact; at rest and
    // under a pure translation (a platform carrying the foot) it changes nothing.
    NM_REQUIRE_BALANCE_MODEL(red);
    const Model& model = *red;
    std::mt19937 rng(53);
    Data data(model);
    BalanceTasks bt(model);
    std::vector<Task*>& tasks = bt.all;
    const std::vector<ContactPoint> contacts = feet(model, false, true);
    SupportConsistentControl still(model, contacts, {3, 3, 3}, floatingBaseDofs(model));
    SupportConsistentControl damped(model, contacts, {3, 3, 3}, floatingBaseDofs(model));
    const Eigen::Vector3d D(7.0, 2.0, 0.5);
    damped.setSupportDamping(D);
    EXPECT_EQ(damped.supportDamping(), D);
    EXPECT_THROW(damped.setSupportDamping(Eigen::Vector3d(1.0, -1.0, 0.0)), std::invalid_argument);
    EXPECT_THROW(damped.setSupportDamping(Eigen::Vector3d(std::nan(""), 0.0, 0.0)),
                 std::invalid_argument);
    EXPECT_EQ(damped.supportDamping(), D);
    const int calcn = model.bodyIndex("calcn_r");
    for (int trial = 0; trial < 3; ++trial) {
        const Eigen::VectorXd q = randomPose(model, rng);
        const std::vector<Eigen::VectorXd> xdd = {randomVector(3, rng), randomVector(3, rng),
                                                  randomVector(3, rng)};
        // Moving support: random speeds.
        setState(model, data, q, randomVector(model.nu(), rng));
        still.compute(model, data, tasks, xdd);
        const Eigen::VectorXd qdd0 = still.accelerations();
        damped.compute(model, data, tasks, xdd);
        Eigen::MatrixXd Jf;
        calcFrameJacobian(model, data, calcn, Jf);
        const Eigen::Vector3d w = Jf.topRows(3) * data.u;
        EXPECT_GT(w.norm(), 0.1);  // the foot really rotates
        const Eigen::Vector3d alpha = -D.cwiseProduct(w);
        Eigen::Vector3d rbar = Eigen::Vector3d::Zero();
        for (const ContactPoint& c : contacts)
            rbar += calcStationPosition(model, data, c.body, c.station) / contacts.size();
        // Each point: the undamped solution's acceleration plus alpha x (r_i - rbar).
        std::vector<Eigen::Vector3d> want;
        for (const ContactPoint& c : contacts) {
            Eigen::MatrixXd J;
            calcStationJacobian(model, data, c.body, c.station, J);
            want.push_back(J * qdd0 + calcStationJdotU(model, data, c.body, c.station) +
                           alpha.cross(calcStationPosition(model, data, c.body, c.station) - rbar));
        }
        expectSupportConsistent(model, data, damped, contacts, tasks, xdd, 3, "damped", &want);
        // One point in contact: no rotation is seen, nothing is damped (and nothing is NaN).
        std::vector<bool> one(contacts.size(), false);
        one[0] = true;
        still.setContactActive(one);
        damped.setContactActive(one);
        still.compute(model, data, tasks, xdd);
        damped.compute(model, data, tasks, xdd);
        EXPECT_TRUE(damped.torque().allFinite());
        EXPECT_LT((damped.torque() - still.torque()).cwiseAbs().maxCoeff() /
                      std::max(1.0, still.torque().cwiseAbs().maxCoeff()),
                  1e-10);
        std::vector<bool> all(contacts.size(), true);
        still.setContactActive(all);
        damped.setContactActive(all);
        // At rest, and when the whole body translates, the damping term vanishes.
        Eigen::VectorXd translating = Eigen::VectorXd::Zero(model.nu());
        translating[model.coordinateIndex("pelvis_tx")] = 0.4;
        for (const Eigen::VectorXd& u : {restingSpeeds(model, q, contacts, rng), translating}) {
            setState(model, data, q, u);
            still.compute(model, data, tasks, xdd);
            damped.compute(model, data, tasks, xdd);
            const double tmax = std::max(1.0, still.torque().cwiseAbs().maxCoeff());
            EXPECT_LT((damped.torque() - still.torque()).cwiseAbs().maxCoeff() / tmax, 1e-10);
        }
    }
}
