// Thelen (2003) curves, force-velocity inversion, equilibrium and activation dynamics.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "neuromech/muscle/activation.hpp"
#include "neuromech/muscle/muscle_reader.hpp"
#include "neuromech/muscle/thelen2003.hpp"

using namespace neuromech;
namespace th = neuromech::thelen2003;

namespace {
// Central difference of f at x.
template <class F>
double fd(F f, double x, double h = 1e-6) {
    return (f(x + h) - f(x - h)) / (2 * h);
}
MuscleSpec thelenSpec() {
    MuscleSpec s = defaultMuscleSpec(MuscleModel::Thelen2003);
    s.name = "test";
    s.maxIsometricForce = 800;
    s.optimalFiberLength = 0.1;
    s.tendonSlackLength = 0.25;
    s.pennationAngleAtOptimal = 0.2;
    return s;
}
}  // namespace

TEST(Thelen2003Curves, ActiveForceLengthIdentities) {
    EXPECT_DOUBLE_EQ(th::activeForceLength(1.0, 0.45), 1.0);
    // exp(-(l - 1)^2 / k) = 1/e at l = 1 +- sqrt(k).
    EXPECT_NEAR(th::activeForceLength(1.0 + std::sqrt(0.45), 0.45), std::exp(-1.0), 1e-15);
    EXPECT_NEAR(th::activeForceLength(1.0 - std::sqrt(0.5), 0.5), std::exp(-1.0), 1e-15);
    EXPECT_DOUBLE_EQ(th::activeForceLengthDerivative(1.0, 0.45), 0.0);
}

TEST(Thelen2003Curves, PassiveForceLengthIdentities) {
    EXPECT_EQ(th::passiveForceLength(0.8, 5.0, 0.6), 0.0);
    EXPECT_EQ(th::passiveForceLength(1.0, 5.0, 0.6), 0.0);
    EXPECT_NEAR(th::passiveForceLength(1.6, 5.0, 0.6), 1.0, 1e-15);  // f_PE(1 + e0) = 1
    EXPECT_NEAR(th::passiveForceLength(1.5, 4.0, 0.5), 1.0, 1e-15);
    EXPECT_EQ(th::passiveForceLengthDerivative(0.9, 5.0, 0.6), 0.0);
}

TEST(Thelen2003Curves, TendonIsC1AndReachesOneAtFmaxStrain) {
    for (double e0 : {0.033, 0.04, 0.1}) {
        EXPECT_EQ(th::tendonForceLength(1.0, e0), 0.0);
        EXPECT_EQ(th::tendonForceLength(0.99, e0), 0.0);
        EXPECT_NEAR(th::tendonForceLength(1.0 + e0, e0), 1.0, 1e-14);
        // The toe ends where the force is 0.33: e_toe = 99 e0 e^3 / (166 e^3 - 67) (~0.609 e0).
        const double e3 = std::exp(3.0);
        const double eToe = 99 * e0 * e3 / (166 * e3 - 67);
        EXPECT_NEAR(eToe / e0, 0.609, 1e-3);
        const double ltToe = 1.0 + eToe;
        EXPECT_NEAR(th::tendonForceLength(ltToe, e0), 0.33, 1e-14);
        EXPECT_NEAR(th::tendonForceLength(ltToe - 1e-12, e0),
                    th::tendonForceLength(ltToe + 1e-12, e0), 1e-9);
        EXPECT_NEAR(th::tendonForceLengthDerivative(ltToe - 1e-12, e0) /
                        th::tendonForceLengthDerivative(ltToe + 1e-12, e0),
                    1.0, 1e-9);
    }
}

TEST(Thelen2003Curves, DerivativesMatchFiniteDifferences) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> L(0.4, 1.7), LT(0.995, 1.08);
    for (int k = 0; k < 200; ++k) {
        const double l = L(rng), lt = LT(rng);
        EXPECT_NEAR(th::activeForceLengthDerivative(l, 0.45),
                    fd([](double x) { return th::activeForceLength(x, 0.45); }, l), 1e-8);
        if (std::abs(l - 1.0) > 1e-5)
            EXPECT_NEAR(th::passiveForceLengthDerivative(l, 5.0, 0.6),
                        fd([](double x) { return th::passiveForceLength(x, 5.0, 0.6); }, l), 1e-7);
        const double eToe = 99 * 0.04 * std::exp(3.0) / (166 * std::exp(3.0) - 67);
        if (std::abs(lt - 1.0) > 1e-5 && std::abs(lt - 1.0 - eToe) > 1e-5)
            EXPECT_NEAR(th::tendonForceLengthDerivative(lt, 0.04),
                        fd([](double x) { return th::tendonForceLength(x, 0.04); }, lt, 1e-7),
                        1e-5);
    }
}

TEST(Thelen2003Curves, ForceVelocityRelation) {
    const double af = 0.25, flen = 1.4, thr = 0.95;
    for (double a : {0.05, 0.3, 1.0}) {
        for (double fal : {0.4, 1.0}) {
            const double afl = a * fal;
            // Isometric: v = 0 at F = a f_L; full shortening v = -(0.25 + 0.75 a) at F = 0 (eq. 6).
            EXPECT_NEAR(th::normFiberVelocity(a, fal, afl, af, flen, thr), 0.0, 1e-15);
            EXPECT_NEAR(th::normFiberVelocity(a, fal, 0.0, af, flen, thr), -(0.25 + 0.75 * a),
                        1e-15);
            // The linear extrapolation is C1 where it starts.
            const double F0 = thr * afl * flen;
            EXPECT_NEAR(th::normFiberVelocity(a, fal, F0 * (1 - 1e-12), af, flen, thr),
                        th::normFiberVelocity(a, fal, F0 * (1 + 1e-12), af, flen, thr), 1e-9);
            for (double F : {-0.1 * afl, 0.2 * afl, 0.9 * afl, 1.1 * afl, 1.3 * afl, 1.5 * afl}) {
                auto v = [&](double x) { return th::normFiberVelocity(a, fal, x, af, flen, thr); };
                EXPECT_NEAR(
                    th::normFiberVelocityDerivative(a, fal, F, af, flen, thr), fd(v, F, 1e-7 * afl),
                    1e-5 * std::abs(th::normFiberVelocityDerivative(a, fal, F, af, flen, thr)));
            }
            // f_V(0) = 1, and f_V inverts the relation.
            EXPECT_NEAR(th::forceVelocityMultiplier(a, fal, 0.0, af, flen, thr, 1e-13, 100), 1.0,
                        1e-12);
            for (double vN : {-0.5, -0.1, 0.05, 0.3, 2.0}) {
                const double f = th::forceVelocityMultiplier(a, fal, vN, af, flen, thr, 1e-14, 100);
                if (vN > -(0.25 + 0.75 * a))
                    EXPECT_NEAR(th::normFiberVelocity(a, fal, a * fal * f, af, flen, thr), vN,
                                1e-12);
                else  // faster than Thelen's maximum shortening velocity: f_V clamped at 0
                    EXPECT_EQ(f, 0.0);
            }
        }
    }
}

TEST(Thelen2003Curves, ForceVelocityClosedFormInvertsTheRelation) {
    // The closed-form f_V against the relation itself (round trip v -> f_V -> v), against
    // Newton's method (OpenSim's calcfvInv) to 1e-12 (then one step more), and against it at
    // OpenSim's tolerance 1e-6, on every piece: extrapolated shortening, shortening, lengthening,
    // extrapolated lengthening.
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> A(0.01, 1.0), FAL(0.05, 1.0), V(-1.5, 1.5);
    int pieces[4] = {0, 0, 0, 0};
    for (double af : {0.25, 0.3}) {
        for (double flen : {1.4, 1.8}) {
            for (double thr : {0.95, 0.99}) {
                for (int k = 0; k < 300; ++k) {
                    const double a = A(rng), fal = FAL(rng), v = V(rng), afl = a * fal;
                    const double f =
                        th::forceVelocityMultiplierClosedForm(a, fal, v, af, flen, thr);
                    const double s = 0.25 + 0.75 * a;
                    if (v <= -s) {  // faster than Thelen's maximum shortening velocity
                        EXPECT_EQ(f, 0.0);
                        ++pieces[0];
                        continue;
                    }
                    const double F = afl * f;
                    ++pieces[F <= afl ? 1 : (F < thr * afl * flen ? 2 : 3)];
                    EXPECT_NEAR(th::normFiberVelocity(a, fal, F, af, flen, thr), v, 1e-12)
                        << "a " << a << " fal " << fal << " v " << v;
                    const double newton =
                        th::forceVelocityMultiplier(a, fal, v, af, flen, thr, 1e-12, 100);
                    EXPECT_NEAR(f, newton, 1e-12 * std::max(1.0, f));
                    // OpenSim's tolerance: 1e-6 in velocity, then one more Newton step.
                    const double loose =
                        th::forceVelocityMultiplier(a, fal, v, af, flen, thr, 1e-6, 100);
                    EXPECT_NEAR(f, loose, 1e-6 * std::max(1.0, f));
                }
            }
        }
    }
    for (int p : pieces) EXPECT_GT(p, 50);
    // The ends of the pieces: isometric, zero force, the start of the lengthening extrapolation.
    const double a = 0.6, fal = 0.8, af = 0.25, flen = 1.4, thr = 0.95, afl = a * fal;
    EXPECT_EQ(th::forceVelocityMultiplierClosedForm(a, fal, 0.0, af, flen, thr), 1.0);
    EXPECT_EQ(th::forceVelocityMultiplierClosedForm(a, fal, -(0.25 + 0.75 * a), af, flen, thr),
              0.0);
    const double F0 = thr * afl * flen, v0 = th::normFiberVelocity(a, fal, F0, af, flen, thr);
    EXPECT_NEAR(th::forceVelocityMultiplierClosedForm(a, fal, v0, af, flen, thr), F0 / afl, 1e-13);
}

TEST(Thelen2003Muscle, PennationKeepsThicknessConstant) {
    Thelen2003Muscle m(thelenSpec());
    const double h = 0.1 * std::sin(0.2);
    for (double l : {0.06, 0.1, 0.14})
        EXPECT_NEAR(l * std::sin(m.pennation().pennationAngle(l)), h, 1e-15);
    EXPECT_NEAR(m.pennation().pennationAngle(0.1), 0.2, 1e-15);
    // Below h / sin(alpha_max) the angle is alpha_max = acos(0.1).
    EXPECT_NEAR(m.minimumFiberLength(), h / std::sin(std::acos(0.1)), 1e-15);
    EXPECT_NEAR(m.pennation().pennationAngle(0.5 * m.minimumFiberLength()), std::acos(0.1), 1e-15);
}

TEST(Thelen2003Muscle, EquilibriumBalancesFiberAndTendon) {
    Thelen2003Muscle m(thelenSpec());
    for (double a : {0.01, 0.2, 1.0}) {
        for (double lMT : {0.32, 0.35, 0.38}) {
            EquilibriumResult r = m.equilibrium(a, lMT, 0.0);
            ASSERT_EQ(r.status, EquilibriumStatus::Converged) << r.message;
            const MuscleState& s = r.state;
            EXPECT_NEAR(s.fiberForceAlongTendon, s.tendonForce, 1e-8 * 800 * 2);
            EXPECT_NEAR(s.fiberLength * std::cos(s.pennationAngle) + s.tendonLength, lMT, 1e-15);
            EXPECT_NEAR(s.tendonForce, 800 * th::tendonForceLength(s.tendonLength / 0.25, 0.04),
                        1e-10);
            EXPECT_NEAR(s.activeFiberForce + s.passiveFiberForce, s.fiberForce, 1e-9);
            EXPECT_NEAR(
                s.normFiberVelocity, 0.0,
                1e-4);  // isometric MTU: fiber nearly static (OpenSim's loose f_V tolerance)
        }
    }
    // Lengthening MTU: the fiber lengthens too and produces more force than isometric.
    const EquilibriumResult iso = m.equilibrium(0.5, 0.35, 0.0),
                            ecc = m.equilibrium(0.5, 0.35, 0.2);
    ASSERT_EQ(ecc.status, EquilibriumStatus::Converged);
    EXPECT_GT(ecc.state.fiberVelocity, 0.0);
    EXPECT_GT(ecc.state.tendonForce, iso.state.tendonForce);
}

TEST(Thelen2003Muscle, RigidTendonVariant) {
    MuscleSpec s = thelenSpec();
    s.ignoreTendonCompliance = true;
    Thelen2003Muscle m(s);
    EquilibriumResult r = m.equilibrium(0.6, 0.34, -0.05);
    ASSERT_EQ(r.status, EquilibriumStatus::RigidTendon);
    const MuscleState& st = r.state;
    EXPECT_NEAR(st.tendonLength, 0.25, 1e-15);
    EXPECT_NEAR(st.fiberVelocity, -0.05 * std::cos(st.pennationAngle), 1e-15);
    EXPECT_NEAR(st.tendonForce, st.fiberForce * std::cos(st.pennationAngle), 1e-9);
    EXPECT_LT(st.forceVelocityMultiplier, 1.0);  // shortening
    EXPECT_NEAR(
        th::normFiberVelocity(0.6, st.activeForceLengthMultiplier,
                              0.6 * st.activeForceLengthMultiplier * st.forceVelocityMultiplier,
                              0.25, 1.4, 0.95),
        st.normFiberVelocity, 1e-12);
}

TEST(Thelen2003Muscle, RigidTendonForceVelocityInvertsThelensRelationBothWays) {
    // Shortening and lengthening (and past the lengthening extrapolation threshold): the rigid
    // state's f_V is the root of Thelen's relation v(a, f_L, F) at the fiber's velocity, or 0
    // where the fiber shortens faster than the relation's v(F = 0).
    MuscleSpec s = thelenSpec();
    s.ignoreTendonCompliance = true;
    Thelen2003Muscle m(s);
    for (double vMT : {-0.3, -0.02, 0.0, 0.02, 0.3, 2.0})
        for (double a : {0.01, 0.2, 1.0}) {
            const MuscleState st = m.state(a, 0.34, vMT, 0.0);
            const double v = th::normFiberVelocity(
                st.activation, st.activeForceLengthMultiplier,
                st.activation * st.activeForceLengthMultiplier * st.forceVelocityMultiplier, s.af,
                s.flen, s.fvLinearExtrapThreshold);
            if (st.forceVelocityMultiplier > 0.0) {
                EXPECT_NEAR(v, st.normFiberVelocity, 1e-12) << "vMT " << vMT << " a " << a;
            } else {  // faster than v(F = 0) = -(0.25 + 0.75 a): the force is clamped at 0
                EXPECT_LE(st.normFiberVelocity, -(0.25 + 0.75 * st.activation) + 1e-12);
            }
        }
}

TEST(Thelen2003Muscle, IgnoringActivationDynamicsMeansNoActivationRate) {
    // An extension (OpenSim's Thelen2003Muscle rejects the flag): activation = excitation.
    MuscleSpec s = thelenSpec();
    EXPECT_GT(Thelen2003Muscle(s).activationDerivative(0.8, 0.2), 0.0);
    s.ignoreActivationDynamics = true;
    Thelen2003Muscle m(s);
    EXPECT_EQ(m.activationDerivative(0.8, 0.2), 0.0);
    EXPECT_EQ(m.activationDerivative(0.1, 0.6), 0.0);
}

TEST(Thelen2003Muscle, RejectsBadParametersByName) {
    MuscleSpec s = thelenSpec();
    s.flen = 0.9;
    try {
        Thelen2003Muscle m(s);
        FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("'test'"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("Flen"), std::string::npos);
    }
    s = thelenSpec();
    s.minimumActivation = 0.0;
    EXPECT_THROW(Thelen2003Muscle{s}, std::invalid_argument);
}

TEST(Activation, FirstOrderThelen) {
    const double ta = 0.015, td = 0.05;
    // Activating: tau = tau_act (0.5 + 1.5 a).
    EXPECT_NEAR(firstOrderActivationDerivative(0.8, 0.2, ta, td, 0.01), 0.6 / (ta * 0.8), 1e-12);
    // Deactivating: tau = tau_deact / (0.5 + 1.5 a).
    EXPECT_NEAR(firstOrderActivationDerivative(0.1, 0.6, ta, td, 0.01), -0.5 * 1.4 / td, 1e-12);
    EXPECT_EQ(firstOrderActivationDerivative(0.3, 0.3, ta, td, 0.01), 0.0);
    // Below the minimum the activation is clamped.
    EXPECT_NEAR(firstOrderActivationDerivative(0.5, 0.0, ta, td, 0.01),
                firstOrderActivationDerivative(0.5, 0.01, ta, td, 0.01), 1e-15);
}

TEST(Activation, DeGrooteTanhSmoothing) {
    const double ta = 0.015, td = 0.06;
    EXPECT_EQ(deGrooteActivationDerivative(0.4, 0.4, ta, td, 0.1), 0.0);
    // Large b approaches the switched first-order model.
    EXPECT_NEAR(deGrooteActivationDerivative(0.9, 0.2, ta, td, 1e4), 0.7 / (ta * 0.8), 1e-9);
    EXPECT_NEAR(deGrooteActivationDerivative(0.1, 0.6, ta, td, 1e4), -0.5 * 1.4 / td, 1e-9);
    // b -> 0: the mean of the two rates.
    const double f = 0.5 * (1.0 / (ta * 0.8) + 0.8 / td) * 0.7;
    EXPECT_NEAR(deGrooteActivationDerivative(0.9, 0.2, ta, td, 1e-12), f, 1e-9);
}
