// Tests of the prioritized composition (control/prioritized_control.cpp, Sentis & Khatib 2005)
// on gait2392 (23 DoF, every DoF actuated): exact tracking of feasible tasks through the
// forward-dynamics kernel, priority order when tasks conflict, and swapping the order.
#include "control_fixtures.hpp"
#include "neuromech/control/com_task.hpp"
#include "neuromech/control/operational_space.hpp"
#include "neuromech/control/orientation_task.hpp"
#include "neuromech/control/posture_task.hpp"
#include "neuromech/control/prioritized_control.hpp"
#include "neuromech/control/station_task.hpp"

using namespace neuromech;
using namespace neuromech::test;

namespace {
// Task accelerations J qdd + Jdot u of the forward dynamics under `gamma` (independent of the
// controller's own qdd).
Eigen::VectorXd taskAcceleration(const Model& model, Data& data, Task& task,
                                 const Eigen::VectorXd& gamma) {
    computeForwardDynamics(model, data, gamma);
    task.update(model, data);
    return task.jacobian() * data.qdd + task.jdotU();
}
}  // namespace

TEST(PrioritizedControl, FeasibleTasksAreTrackedExactly) {
    NM_REQUIRE_MODEL(full, kGait2392);
    NM_REQUIRE_BALANCE_MODEL(red);
    std::mt19937 rng(41);
    for (const ModelPtr& mp : {full, red}) {
        const Model& model = *mp;
        Data data(model);
        ComTask com(model);
        const int foot = model.bodyIndex("calcn_l");
        StationTask swing(model, foot, model.bodyMassCenter(foot));
        OrientationTask torso(model, model.bodyIndex("torso"));
        std::vector<Task*> tasks = {&com, &swing, &torso};
        PrioritizedControl ctrl(model, {3, 3, 3});
        for (int trial = 0; trial < 3; ++trial) {
            setState(model, data, randomPose(model, rng), randomVector(model.nu(), rng));
            std::vector<Eigen::VectorXd> xdd = {
                randomVector(3, rng, 2.0), randomVector(3, rng, 2.0), randomVector(3, rng, 2.0)};
            ctrl.setPriorityOrder(trial == 1 ? std::vector<int>{2, 0, 1}
                                             : std::vector<int>{0, 1, 2});
            ctrl.compute(model, data, tasks, xdd);
            for (int t = 0; t < 3; ++t) {
                EXPECT_EQ(ctrl.recursion().rank(t), 3);
                EXPECT_LT((taskAcceleration(model, data, *tasks[t], ctrl.torque()) - xdd[t])
                              .cwiseAbs()
                              .maxCoeff(),
                          1e-9)
                    << model.name() << " task " << t;
            }
            // The controller's accelerations are those of the forward dynamics.
            computeForwardDynamics(model, data, ctrl.torque());
            EXPECT_LT((ctrl.accelerations() - data.qdd).cwiseAbs().maxCoeff(), 1e-9);
            // A lower task's command does not change the higher tasks' accelerations.
            const Eigen::VectorXd gamma = ctrl.torque();
            xdd[2] += Eigen::Vector3d(5, -3, 1);
            ctrl.setPriorityOrder({0, 1, 2});
            ctrl.compute(model, data, tasks, xdd);
            const Eigen::VectorXd dg = ctrl.torque() - gamma;
            if (trial != 1) {
                for (int t = 0; t < 2; ++t) {
                    const Eigen::MatrixXd Minv = denseMInv(model, data);
                    EXPECT_LT((tasks[t]->jacobian() * Minv * dg).cwiseAbs().maxCoeff(), 1e-9);
                }
            }
        }
    }
}

TEST(PrioritizedControl, ConflictingTasksAreTrackedInPriorityOrder) {
    NM_REQUIRE_MODEL(full, kGait2392);
    const Model& model = *full;
    Data data(model);
    std::mt19937 rng(42);
    const int foot = model.bodyIndex("calcn_l");
    StationTask swing(model, foot, model.bodyMassCenter(foot));
    std::vector<int> all(model.nu());
    for (int i = 0; i < model.nu(); ++i) all[i] = i;
    PostureTask posture(model, all);  // every DoF: conflicts with any other task
    std::vector<Task*> tasks = {&swing, &posture};
    PrioritizedControl ctrl(model, {3, model.nu()});
    setState(model, data, randomPose(model, rng), randomVector(model.nu(), rng));
    const std::vector<Eigen::VectorXd> xdd = {randomVector(3, rng, 2.0),
                                              randomVector(model.nu(), rng, 2.0)};
    // Swing foot first: it is exact; the posture gets the least-squares remainder: its residual
    // lies in the null space of its projected inverse inertia J_{2|1} M^-1 J_{2|1}^T.
    ctrl.compute(model, data, tasks, xdd);
    EXPECT_EQ(ctrl.recursion().rank(1), model.nu() - 3);
    EXPECT_LT((taskAcceleration(model, data, swing, ctrl.torque()) - xdd[0]).cwiseAbs().maxCoeff(),
              1e-9);
    const Eigen::VectorXd r = xdd[1] - taskAcceleration(model, data, posture, ctrl.torque());
    EXPECT_GT(r.norm(), 1e-3);
    const Eigen::MatrixXd& li = ctrl.recursion().lambdaInv(1);
    EXPECT_LT((li * r).norm() / (li.norm() * r.norm()), 1e-12);
    // Posture first: qdd = xdd_posture exactly, and the swing foot gets nothing more.
    ctrl.setPriorityOrder({1, 0});
    ctrl.compute(model, data, tasks, xdd);
    EXPECT_EQ(ctrl.recursion().rank(0), 0);
    EXPECT_LT((ctrl.accelerations() - xdd[1]).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_GT((taskAcceleration(model, data, swing, ctrl.torque()) - xdd[0]).norm(), 1e-3);
    EXPECT_THROW(ctrl.setPriorityOrder({0, 0}), std::invalid_argument);
}
