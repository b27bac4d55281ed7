// De Groote et al. (2016) curves and muscle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "neuromech/muscle/degroote2016.hpp"
#include "neuromech/muscle/muscle_reader.hpp"

using namespace neuromech;
namespace dg = neuromech::degroote2016;

namespace {
template <class F>
double fd(F f, double x, double h = 1e-6) {
    return (f(x + h) - f(x - h)) / (2 * h);
}
}  // namespace

TEST(DeGroote2016Curves, KeyPointsAndKnownValues) {
    EXPECT_NEAR(dg::activeForceLength(1.0), 1.0, 1e-12);   // f_L(1) = 1
    EXPECT_NEAR(dg::forceVelocity(-1.0), 0.0, 1e-12);      // f_V(-1) = 0
    EXPECT_NEAR(dg::forceVelocity(0.0), 1.0, 1e-12);       // f_V(0) = 1
    EXPECT_NEAR(dg::passiveForceLength(0.2), 0.0, 1e-15);  // f_PE(0.2) = 0
    EXPECT_NEAR(dg::passiveForceLength(1.6), 1.0, 1e-14);  // f_PE(1 + e0) = 1
    EXPECT_NEAR(dg::tendonForceLength(1.0), 0.0, 1e-15);
    EXPECT_NEAR(dg::tendonForceLength(1.049), 1.0, 1e-14);
    // Values printed by the PyPI opensim 4.6 DeGrooteFregly2016Muscle.
    EXPECT_NEAR(dg::activeForceLength(0.5), 0.05411215301427433, 1e-15);
    EXPECT_NEAR(dg::activeForceLength(0.8), 0.8364395661146519, 1e-15);
    EXPECT_NEAR(dg::activeForceLength(1.3), 0.5811888983785027, 1e-15);
    EXPECT_NEAR(dg::activeForceLengthDerivative(1.3), -2.155303782156125, 1e-13);
    EXPECT_NEAR(dg::forceVelocity(-0.5), 0.2340363935488039, 1e-15);
    EXPECT_NEAR(dg::forceVelocity(0.5), 1.5884234012498917, 1e-15);
    EXPECT_NEAR(dg::forceVelocity(1.0), 1.7943429635553223, 1e-15);
    EXPECT_NEAR(dg::passiveForceLength(1.0), 0.01822882382007152, 1e-15);
    EXPECT_NEAR(dg::passiveForceLengthDerivative(1.3), 0.9023150105766263, 1e-14);
    EXPECT_NEAR(dg::tendonForceLength(1.02), 0.21556862460054138, 1e-15);
    // The tendon stiffness of the default strain (De Groote et al. use kT = 35 with e0 = 0.0474).
    EXPECT_NEAR(dg::tendonStiffness(0.049), std::log(6.0) / 0.049, 1e-12);
}

TEST(DeGroote2016Curves, InversesAndDerivatives) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> L(0.3, 1.7), V(-0.95, 0.95), T(0.0, 2.0), W(1.0, 2.0);
    for (int k = 0; k < 200; ++k) {
        const double l = L(rng), v = V(rng), ft = T(rng), w = W(rng);
        EXPECT_NEAR(dg::forceVelocityInverse(dg::forceVelocity(v)), v, 1e-13);
        EXPECT_NEAR(dg::tendonForceLength(dg::tendonForceLengthInverse(ft)), ft, 1e-13);
        EXPECT_NEAR(dg::activeForceLengthDerivative(l, w),
                    fd([&](double x) { return dg::activeForceLength(x, w); }, l), 1e-8);
        EXPECT_NEAR(dg::passiveForceLengthDerivative(l),
                    fd([](double x) { return dg::passiveForceLength(x); }, l), 1e-8);
        EXPECT_NEAR(dg::forceVelocityDerivative(v),
                    fd([](double x) { return dg::forceVelocity(x); }, v), 1e-8);
        const double lt = 1.0 + 0.06 * T(rng) / 2;
        EXPECT_NEAR(dg::tendonForceLengthDerivative(lt),
                    fd([](double x) { return dg::tendonForceLength(x); }, lt), 1e-6);
    }
    // A wider curve (width scale 2) reaches at l = 1 + 2 d what the default reaches at 1 + d.
    EXPECT_NEAR(dg::activeForceLength(1.4, 2.0), dg::activeForceLength(1.2, 1.0), 1e-15);
}

namespace {
MuscleSpec dgSpec(bool rigid) {
    MuscleSpec s = defaultMuscleSpec(MuscleModel::DeGrooteFregly2016);
    s.name = "dg";
    s.maxIsometricForce = 1500;
    s.optimalFiberLength = 0.09;
    s.tendonSlackLength = 0.25;
    s.pennationAngleAtOptimal = 0.15;
    s.fiberDamping = 0.01;
    s.ignoreTendonCompliance = rigid;
    return s;
}
}  // namespace

TEST(DeGroote2016Muscle, CompliantEquilibriumByBisection) {
    DeGroote2016Muscle m(dgSpec(false));
    for (double a : {0.02, 0.4, 1.0}) {
        for (double v : {-0.2, 0.0, 0.3}) {
            EquilibriumResult r = m.equilibrium(a, 0.33, v);
            ASSERT_EQ(r.status, EquilibriumStatus::Converged) << r.message;
            EXPECT_LT(std::abs(m.equilibriumResidual(a, 0.33, v, r.fiberStateValue)), 1e-9);
            const MuscleState& st = r.state;
            EXPECT_NEAR(st.fiberLength * std::sin(st.pennationAngle), 0.09 * std::sin(0.15), 1e-15);
            EXPECT_NEAR(st.fiberLengthAlongTendon + st.tendonLength, 0.33, 1e-15);
            EXPECT_NEAR(st.tendonForce, 1500 * r.fiberStateValue, 1e-12);
        }
    }
    // Too short to pull: the residual has one sign on [0, 5].
    EquilibriumResult slack = m.equilibrium(0.5, 0.1, 0.0);
    EXPECT_EQ(slack.status, EquilibriumStatus::Failed);
    EXPECT_NE(slack.message.find("'dg'"), std::string::npos);
    EXPECT_TRUE(std::isnan(slack.state.tendonForce));
}

TEST(DeGroote2016Muscle, RigidTendon) {
    DeGroote2016Muscle m(dgSpec(true));
    EquilibriumResult r = m.equilibrium(0.7, 0.33, -0.1);
    ASSERT_EQ(r.status, EquilibriumStatus::RigidTendon);
    const MuscleState& st = r.state;
    EXPECT_NEAR(st.tendonLength, 0.25, 1e-15);
    EXPECT_NEAR(st.fiberVelocity, -0.1 * std::cos(st.pennationAngle), 1e-15);
    EXPECT_NEAR(st.forceVelocityMultiplier, dg::forceVelocity(st.normFiberVelocity), 1e-15);
    const double fm = 1500 * (0.7 * st.activeForceLengthMultiplier * st.forceVelocityMultiplier +
                              st.passiveForceMultiplier + 0.01 * st.normFiberVelocity);
    EXPECT_NEAR(st.tendonForce, fm * std::cos(st.pennationAngle), 1e-10);
}

TEST(DeGroote2016Muscle, RejectsBadParametersByName) {
    MuscleSpec s = dgSpec(false);
    s.activeForceWidthScale = 0.5;
    try {
        DeGroote2016Muscle m(s);
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("'dg'"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("active_force_width_scale"), std::string::npos);
    }
}
