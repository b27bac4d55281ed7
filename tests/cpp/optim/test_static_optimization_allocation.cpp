// StaticOptimizationAllocation on gait10dof18musc (18 muscles with physiology, a reserve on
// every coordinate): given desired torques, the applied generalized forces meet them, the
// activations equal whole-trial SO's on the inverse-dynamics torques of the same motion, and
// they are written as excitations for a muscle-driven simulation.
#include <gtest/gtest.h>

#include <random>

#include "../test_support.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/multibody/scaling.hpp"
#include "neuromech/muscle/muscle_reader.hpp"
#include "neuromech/optim/static_optimization_allocation.hpp"
#include "optim_fixtures.hpp"

using namespace neuromech;

TEST(StaticOptimizationAllocation, MeetsDesiredTorquesAsWholeTrialSO) {
    NM_REQUIRE_MODEL(model, test::kGait10dof);
    const test::MuscleTable mt = test::muscleTable(*model);
    const auto& [specs, ps, rows, fmax, coords] = mt;
    const int nm = static_cast<int>(specs.size()), nu = model->nu();
    StaticOptimizationAllocation alloc(model, ps, rows, fmax, InextensibleTendonForce(specs),
                                       coords, 100.0);
    // The reference: StaticOptimizationTrial's own frame from (q, u, qdd).
    std::vector<SOActuatorSpec> reserves(nu);
    for (int c = 0; c < nu; ++c) reserves[c].coordinate = c, reserves[c].optimalForce = 100;
    Eigen::VectorXd lo(nm + nu), hi(nm + nu);
    lo << Eigen::VectorXd::Zero(nm), Eigen::VectorXd::Constant(nu, -1e9);
    hi << Eigen::VectorXd::Ones(nm), Eigen::VectorXd::Constant(nu, 1e9);
    StaticOptimizationTrial ref(*model, ps, rows, fmax, InextensibleTendonForce(specs), reserves,
                                lo, hi);
    ASSERT_EQ(alloc.numExcitations(), nm);
    Data data(*model), rd(*model);
    std::mt19937 rng(5);
    Eigen::VectorXd xr = Eigen::VectorXd::Zero(nm + nu), fr(nm + nu);
    ControllerOutput out{Eigen::VectorXd::Zero(nu), Eigen::VectorXd::Zero(nm)};
    for (int frame = 0; frame < 4; ++frame) {
        const Eigen::VectorXd q = test::randomPose(*model, rng),
                              u = test::randomVector(nu, rng, 0.5),
                              qdd = test::randomVector(nu, rng, 2.0);
        ref.solveFrame(rd, q, u, qdd, nullptr, xr, fr);
        setState(*model, data, q, u);
        computeInverseDynamics(*model, data, qdd);
        const Eigen::VectorXd tau = data.tau;
        setState(*model, data, q, u);
        ControllerInput in{0.0, model.get(), &data, &q, &u, nullptr};
        // Torque-driven (no excitations): the muscles' and reserves' torques meet tau.
        ControllerOutput torques{Eigen::VectorXd::Zero(nu), Eigen::VectorXd()};
        alloc.allocate(in, tau, torques);
        EXPECT_LT((torques.tau - tau).cwiseAbs().maxCoeff(), 1e-8);
        // Muscle-driven: excitations, and the reserve torques only (one per coordinate here).
        alloc.allocate(in, tau, out);
        ASSERT_EQ(alloc.lastReport().status, BoundedQPResult::Status::Optimal);
        EXPECT_LT((out.tau - alloc.reserveTorques()).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT((alloc.activations() - xr.head(nm)).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_EQ((out.excitations - alloc.activations()).norm(), 0.0);
        EXPECT_LT((alloc.reserveTorques() - fr.tail(nu)).cwiseAbs().maxCoeff(), 1e-6);
    }
    EXPECT_EQ(alloc.steps(), 8);
    EXPECT_EQ(alloc.failures(), 0);
    EXPECT_THROW(StaticOptimizationAllocation(model, ps, rows, fmax, std::nullopt, {nu}, 1.0),
                 std::out_of_range);
}

TEST(StaticOptimizationAllocation, WorksInItsOwnModelOnAnotherPlant) {
    // Given the state of a plant with bones 10% longer, the allocation computes its muscle paths
    // and torques in the model it was built for at that state: the same activations and
    // reserves, to the bit, as given that model's own kinematics. A plant with other
    // coordinates is refused by initialize().
    NM_REQUIRE_MODEL(model, test::kGait10dof);
    const test::MuscleTable mt = test::muscleTable(*model);
    const auto& [specs, ps, rows, fmax, coords] = mt;
    const int nm = static_cast<int>(specs.size()), nu = model->nu();
    ScaleFactors longer;
    longer.length = 1.1;
    const ModelPtr plant = Model::build(scaleModel(model->spec(), longer));
    std::mt19937 rng(11);
    const Eigen::VectorXd q = test::randomPose(*model, rng), u = test::randomVector(nu, rng, 0.5),
                          tau = test::randomVector(nu, rng, 20.0);
    auto solve = [&](const ModelPtr& simulated, Eigen::VectorXd& act, Eigen::VectorXd& res) {
        StaticOptimizationAllocation alloc(model, ps, rows, fmax, InextensibleTendonForce(specs),
                                           coords, 100.0);
        alloc.initialize(*simulated);
        Data data(*simulated);
        setState(*simulated, data, q, u);
        ControllerInput in{0.0, simulated.get(), &data, &q, &u, nullptr};
        ControllerOutput out{Eigen::VectorXd::Zero(nu), Eigen::VectorXd::Zero(nm)};
        alloc.allocate(in, tau, out);
        act = alloc.activations();
        res = alloc.reserveTorques();
        return alloc.lastReport().status;
    };
    Eigen::VectorXd a0, r0, a1, r1;
    ASSERT_EQ(solve(model, a0, r0), BoundedQPResult::Status::Optimal);
    ASSERT_EQ(solve(plant, a1, r1), BoundedQPResult::Status::Optimal);
    EXPECT_EQ(a1, a0);
    EXPECT_EQ(r1, r0);
    ASSERT_GT(a0.maxCoeff(), 1e-3);
    const ModelPtr fewer = Model::build(lockCoordinates(model->spec(), {"lumbar_extension"}, {0}));
    StaticOptimizationAllocation alloc(model, ps, rows, fmax, std::nullopt, coords, 100.0);
    try {
        alloc.initialize(*fewer);
        ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("the simulated one has nq = " +
                                             std::to_string(model->nq() - 1)),
                  std::string::npos)
            << e.what();
    }
}

TEST(StaticOptimizationAllocation, ForwardForcesMakeTheForwardMusclesForceWhileMoving) {
    // Thelen 2003's maximum shortening velocity scales with 0.25 + 0.75 a, so a rigid-tendon
    // muscle's force is not linear in activation when it moves and OpenSim's force at full
    // activation mispredicts what the forward muscles make at the optimal activations. With
    // the forward muscles' own forces linearized at the last step's activations (Newton's
    // tangent), repeated steps at one
    // moving state reach a fixed point at which the forward muscles' generalized force
    // (independently evaluated: MuscleSet::state at the excitations) plus the reserves equals
    // the desired torque; without it they miss it.
    NM_REQUIRE_MODEL(model, test::kGait2392);
    const test::MuscleTable mt = test::muscleTable(*model);
    const auto& [specs, ps, rows, fmax, coords] = mt;
    const int nm = static_cast<int>(specs.size()), nu = model->nu();
    std::vector<MuscleSpec> rigid = specs;
    for (MuscleSpec& s : rigid) s.ignoreTendonCompliance = true;
    const MuscleSet forward(rigid);
    std::mt19937 rng(17);
    Eigen::VectorXd q = model->defaultQ();
    q += 0.1 * test::randomVector(model->nq(), rng);
    const Eigen::VectorXd u = test::randomVector(nu, rng, 1.5);
    Data data(*model);
    setState(*model, data, q, u);
    Eigen::VectorXd lengths(nm), speeds(nm);
    Eigen::MatrixXd R(nm, nu);
    ps.computeLengthsAndMomentArms(*model, data, lengths, R);
    speeds = -R * u;
    // The forward muscles' generalized force at activations a.
    auto muscleTorque = [&](const Eigen::VectorXd& a) {
        Eigen::VectorXd f(nm);
        for (int j = 0; j < nm; ++j)
            f[j] = forward.state(j, a[j], lengths[j], speeds[j], 0.0).tendonForce;
        return Eigen::VectorXd(R.transpose() * f);
    };
    // A torque the muscles can make: theirs at random activations in [0.05, 0.4].
    Eigen::VectorXd aTrue(nm);
    for (int j = 0; j < nm; ++j) aTrue[j] = std::uniform_real_distribution<>(0.05, 0.4)(rng);
    const Eigen::VectorXd tau = muscleTorque(aTrue);
    ASSERT_GT(speeds.cwiseAbs().maxCoeff(), 0.1);  // the muscles move
    ControllerInput in{0.0, model.get(), &data, &q, &u, nullptr};
    auto plantError = [&](bool linearized, int steps, double* lastChange) {
        StaticOptimizationAllocation alloc(model, ps, rows, fmax, InextensibleTendonForce(specs),
                                           coords, 1.0, forward);
        alloc.setForwardForces(linearized);
        EXPECT_EQ(alloc.forwardForces(), linearized);
        ControllerOutput out{Eigen::VectorXd::Zero(nu), Eigen::VectorXd::Zero(nm)};
        Eigen::VectorXd prev = Eigen::VectorXd::Zero(nm);
        for (int k = 0; k < steps; ++k) {
            prev = out.excitations;
            alloc.allocate(in, tau, out);
            EXPECT_EQ(alloc.lastReport().status, BoundedQPResult::Status::Optimal);
        }
        if (lastChange) *lastChange = (out.excitations - prev).cwiseAbs().maxCoeff();
        return (muscleTorque(out.excitations) + out.tau - tau).cwiseAbs().maxCoeff();
    };
    double change = 1.0;
    const double withForward = plantError(true, 40, &change);
    const double without = plantError(false, 1, nullptr);
    std::printf(
        "forward muscles' torque error: with their own forces %.2e N m (last step changed the "
        "activations by %.1e), with OpenSim's force at full activation %.2f N m\n",
        withForward, change, without);
    EXPECT_LT(change, 1e-8);
    EXPECT_LT(withForward, 1e-6);
    EXPECT_GT(without, 1.0);
    // Bad use: no forward muscles; linearization activations of the wrong size.
    StaticOptimizationAllocation plain(model, ps, rows, fmax, InextensibleTendonForce(specs),
                                       coords, 1.0);
    EXPECT_THROW(plain.setForwardForces(true), std::invalid_argument);
    std::vector<SOActuatorSpec> none;
    StaticOptimizationTrial trial(*model, ps, rows, fmax, InextensibleTendonForce(specs), none,
                                  Eigen::VectorXd::Zero(nm), Eigen::VectorXd::Ones(nm), forward);
    EXPECT_THROW(trial.linearizeAt(Eigen::VectorXd::Zero(nm - 1)), std::invalid_argument);
}
