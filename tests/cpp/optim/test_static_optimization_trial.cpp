// Whole-trial static optimization on gait10dof18musc (18 Millard muscles with physiology, a
// reserve on every coordinate): the constraint matrix equals finite differences of the path
// lengths times the muscles' rigid-tendon forces, every frame meets tau within 1e-8 N m with
// the KKT conditions, and a pose no actuator can balance is reported.
#include <gtest/gtest.h>

#include <random>

#include "../test_support.hpp"
#include "neuromech/multibody/dynamics.hpp"
#include "neuromech/multibody/kinematics.hpp"
#include "neuromech/muscle/muscle_reader.hpp"
#include "neuromech/optim/static_optimization_trial.hpp"
#include "optim_fixtures.hpp"

using namespace neuromech;

TEST(StaticOptimizationTrial, MatchesFiniteDifferencesAndMeetsTau) {
    NM_REQUIRE_MODEL(model, test::kGait10dof);
    const test::MuscleTable mt = test::muscleTable(*model);
    const auto& [specs, ps, rows, fmax, coords] = mt;
    const int nm = static_cast<int>(specs.size()), nu = model->nu();
    std::vector<SOActuatorSpec> reserves(nu);
    for (int c = 0; c < nu; ++c) reserves[c].coordinate = c, reserves[c].optimalForce = 100;
    Eigen::VectorXd lo(nm + nu), hi(nm + nu);
    lo << Eigen::VectorXd::Constant(nm, 0.01), Eigen::VectorXd::Constant(nu, -1e6);
    hi << Eigen::VectorXd::Ones(nm), Eigen::VectorXd::Constant(nu, 1e6);
    StaticOptimizationTrial trial(*model, ps, rows, fmax, InextensibleTendonForce(specs), reserves,
                                  lo, hi);
    const InextensibleTendonForce phys(specs);
    Data data(*model), fd(*model);
    std::mt19937 rng(3);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(nm + nu), force(nm + nu), l(nm), lp(nm), lm(nm),
                    v(nm), f(nm);
    for (int frame = 0; frame < 5; ++frame) {
        const Eigen::VectorXd q = test::randomPose(*model, rng),
                              u = test::randomVector(nu, rng, 0.5),
                              qdd = test::randomVector(nu, rng, 2.0);
        const SOFrameReport r = trial.solveFrame(data, q, u, qdd, nullptr, x, force);
        ASSERT_EQ(r.status, BoundedQPResult::Status::Optimal);
        EXPECT_LT(r.torqueResidual, 1e-8);
        EXPECT_LT(r.kktError, 1e-8);
        // Independent A: -dl/dq by central differences (qdot = u here) times the force.
        setState(*model, fd, q, u);
        ps.computeLengths(*model, fd, l);
        ps.computeSpeeds(*model, fd, v);
        phys.calc(l, v, f);
        for (int c = 0; c < nu; ++c) {
            Eigen::VectorXd qq = q;
            const double h = 1e-6;
            qq[c] += h;
            setPosition(*model, fd, qq);
            ps.computeLengths(*model, fd, lp);
            qq[c] -= 2 * h;
            setPosition(*model, fd, qq);
            ps.computeLengths(*model, fd, lm);
            for (int j = 0; j < nm; ++j)
                EXPECT_NEAR(trial.A()(c, j), -(lp[j] - lm[j]) / (2 * h) * f[j],
                            1e-6 * (1 + std::abs(f[j])))
                    << specs[j].name << " coordinate " << c;
            EXPECT_EQ(trial.A()(c, nm + c), 100.0);
        }
        setState(*model, fd, q, u);
        computeInverseDynamics(*model, fd, qdd);
        EXPECT_LT((trial.tau() - fd.tau).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_LT((force.head(nm) - x.head(nm).cwiseProduct(f)).cwiseAbs().maxCoeff(), 1e-9);
    }
    // Without reserves the pelvis translations cannot be balanced by muscles (internal forces).
    std::vector<SOActuatorSpec> none;
    StaticOptimizationTrial weak(*model, ps, rows, fmax, std::nullopt, none, lo.head(nm),
                                 hi.head(nm));
    Eigen::VectorXd xw = Eigen::VectorXd::Zero(nm), fw(nm);
    const Eigen::VectorXd q = test::randomPose(*model, rng), zero = Eigen::VectorXd::Zero(nu);
    const SOFrameReport r = weak.solveFrame(data, q, zero, zero, nullptr, xw, fw);
    EXPECT_NE(r.status, BoundedQPResult::Status::Optimal);
    EXPECT_GT(r.torqueResidual, 1.0);
}
