// Millard et al. (2013) quintic Bezier curves and the equilibrium muscle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "neuromech/muscle/millard2012.hpp"
#include "neuromech/muscle/muscle_reader.hpp"

using namespace neuromech;
namespace mi = neuromech::millard2012;

namespace {
template <class F>
double fd(F f, double x, double h = 1e-6) {
    return (f(x + h) - f(x - h)) / (2 * h);
}
// OpenSim 4.6's curves with their default parameters (the curve classes' constructors).
mi::SmoothSegmentedCurve defaultFal(double minValue = 0.1) {
    return mi::activeForceLengthCurve(0.4441, 0.73, 1.8123, minValue, 0.8616);
}
mi::SmoothSegmentedCurve defaultFv() {
    return mi::forceVelocityCurve(1.4, 0.0, 0.25, 5.0, 0.0, 0.15, 0.6, 0.9);
}
mi::SmoothSegmentedCurve defaultFvInv() {
    return mi::forceVelocityInverseCurve(1.4, 0.1, 0.25, 5.0, 0.1, 0.15, 0.6, 0.9);
}
mi::SmoothSegmentedCurve defaultFpe() {
    return mi::fiberForceLengthCurve(0.0, 0.7, 0.2, 2.0 / 0.7, 0.75);
}
mi::SmoothSegmentedCurve defaultFse() {
    return mi::tendonForceLengthCurve(0.049, 1.375 / 0.049, 2.0 / 3.0, 0.5);
}
}  // namespace

TEST(Millard2012Curves, BezierCornerInterpolatesEndsAndTangents) {
    mi::BezierSegment s = mi::cornerControlPoints(0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 0.5);
    mi::SmoothSegmentedCurve f({s}, 0.0, 1.0, 0.0, 1.0, 0.0, 3.0);
    EXPECT_NEAR(f.value(0.0), 0.0, 1e-15);
    EXPECT_NEAR(f.value(1.0), 1.0, 1e-15);
    EXPECT_NEAR(f.derivative(1e-9, 1), 0.0, 1e-6);
    EXPECT_NEAR(f.derivative(1.0 - 1e-12, 1), 3.0, 1e-6);
    // Linear outside the domain with the end slopes.
    EXPECT_NEAR(f.value(2.0), 4.0, 1e-15);
    EXPECT_NEAR(f.value(-1.0), 0.0, 1e-15);
    // Not a corner: the tangent lines meet beyond the chord.
    EXPECT_THROW(mi::cornerControlPoints(0, 0, 1.0, 1.0, 1.0, 1.0001, 0.5), std::invalid_argument);
}

TEST(Millard2012Curves, KnownValuesOfOpenSimDefaults) {
    // Values printed by the PyPI opensim 4.6 package (ActiveForceLengthCurve() etc., default
    // parameters): the curves must match to the Bezier inversion tolerance.
    const auto fal = defaultFal();
    EXPECT_NEAR(fal.value(0.5), 0.11765335492808801, 1e-12);
    EXPECT_NEAR(fal.value(0.8), 0.87067661327986, 1e-12);
    EXPECT_NEAR(fal.value(1.0), 1.0, 1e-14);
    EXPECT_NEAR(fal.value(1.3), 0.6840319573686932, 1e-12);
    EXPECT_NEAR(fal.value(1.7), 0.1326566444276262, 1e-12);
    EXPECT_NEAR(fal.derivative(0.8, 1), 0.8685816945595795, 1e-10);
    EXPECT_NEAR(fal.derivative(1.3, 1), -1.4014739061738268, 1e-10);
    EXPECT_NEAR(defaultFal(0.0).value(0.5), 0.09853248961876138, 1e-12);
    const auto fv = defaultFv();
    EXPECT_NEAR(fv.value(-0.95), 0.0028515625000000164, 1e-12);
    EXPECT_NEAR(fv.value(-0.5), 0.15808560444169842, 1e-12);
    EXPECT_NEAR(fv.value(-0.1), 0.6252142843129728, 1e-12);
    EXPECT_NEAR(fv.value(0.2), 1.269465061969111, 1e-12);
    EXPECT_NEAR(fv.value(0.7), 1.3623818462599173, 1e-12);
    EXPECT_NEAR(fv.derivative(-0.1, 1), 2.2989532584779333, 1e-10);
    const auto fvi = defaultFvInv();
    EXPECT_NEAR(fvi.value(0.1), -0.6208482613921298, 1e-12);
    EXPECT_NEAR(fvi.value(0.5), -0.16870383313250267, 1e-12);
    EXPECT_NEAR(fvi.value(1.2), 0.07351343185545811, 1e-12);
    EXPECT_NEAR(fvi.value(1.35), 0.6515970244206846, 1e-12);
    const auto fpe = defaultFpe();
    EXPECT_NEAR(fpe.value(1.02), 0.000877438740108086, 1e-12);
    EXPECT_NEAR(fpe.value(1.2), 0.04969203020562088, 1e-12);
    EXPECT_NEAR(fpe.value(1.5), 0.4602615047912092, 1e-12);
    EXPECT_NEAR(fpe.derivative(1.5, 1), 2.3024398443553764, 1e-10);
    const auto fse = defaultFse();
    EXPECT_NEAR(fse.value(1.005), 0.03760449363141661, 1e-12);
    EXPECT_NEAR(fse.value(1.02), 0.2609359826149298, 1e-12);
    EXPECT_NEAR(fse.value(1.04), 0.747448979591838, 1e-12);
    EXPECT_NEAR(fse.derivative(1.02, 1), 19.584008318410284, 1e-9);
}

TEST(Millard2012Curves, Identities) {
    const auto fal = defaultFal();
    EXPECT_NEAR(fal.value(1.0), 1.0, 1e-15);  // f_L(1) = 1
    EXPECT_NEAR(fal.derivative(1.0, 1), 0.0, 1e-12);
    EXPECT_EQ(fal.value(0.3), 0.1);  // minimum value outside the active range
    EXPECT_EQ(fal.value(2.0), 0.1);
    const auto fv = defaultFv();
    EXPECT_NEAR(fv.value(0.0), 1.0, 1e-15);  // f_V(0) = 1
    EXPECT_NEAR(fv.value(-1.0), 0.0, 1e-15);
    EXPECT_NEAR(fv.value(1.0), 1.4, 1e-15);
    EXPECT_NEAR(fv.derivative(0.0, 1), 5.0, 1e-12);  // isometric slope
    const auto fpe = defaultFpe();
    EXPECT_EQ(fpe.value(1.0), 0.0);
    EXPECT_NEAR(fpe.value(1.7), 1.0, 1e-15);
    EXPECT_NEAR(fpe.derivative(1.7, 1), 2.0 / 0.7, 1e-9);
    const auto fse = defaultFse();
    EXPECT_EQ(fse.value(1.0), 0.0);
    EXPECT_NEAR(fse.value(1.049), 1.0, 1e-14);  // f_T(1 + e0) = 1
    EXPECT_NEAR(fse.derivative(1.049, 1), 1.375 / 0.049, 1e-9);
    // The inverse curve (same segments, axes swapped) inverts the curve built from them.
    const auto fvSame = mi::forceVelocityCurve(1.4, 0.1, 0.25, 5.0, 0.1, 0.15, 0.6, 0.9);
    const auto fvi = defaultFvInv();
    for (double v : {-0.99, -0.7, -0.2, 0.0, 0.1, 0.6, 0.95})
        EXPECT_NEAR(fvi.value(fvSame.value(v)), v, 1e-13);
}

TEST(Millard2012Curves, DerivativesMatchFiniteDifferencesAndAreContinuous) {
    const std::vector<std::pair<mi::SmoothSegmentedCurve, std::pair<double, double>>> curves = {
        {defaultFal(), {0.3, 2.0}},
        {defaultFv(), {-1.1, 1.1}},
        {defaultFvInv(), {-0.1, 1.5}},
        {defaultFpe(), {0.9, 1.9}},
        {defaultFse(), {0.99, 1.07}}};
    std::mt19937 rng(11);
    for (const auto& [f, dom] : curves) {
        std::uniform_real_distribution<double> X(dom.first, dom.second);
        for (int k = 0; k < 100; ++k) {
            const double x = X(rng);
            const double h = 1e-6 * (dom.second - dom.first);
            const double d1 = f.derivative(x, 1), d2 = f.derivative(x, 2);
            EXPECT_NEAR(d1, fd([&](double t) { return f.value(t); }, x, h),
                        1e-6 * std::max(1.0, std::abs(d1)));
            EXPECT_NEAR(d2, fd([&](double t) { return f.derivative(t, 1); }, x, h),
                        1e-4 * std::max(1.0, std::abs(d2)));
            double y = 0, dy = 0;
            f.valueAndDerivative(x, y, dy);
            EXPECT_EQ(y, f.value(x));
            EXPECT_EQ(dy, d1);
        }
        // C1 at every segment junction.
        for (const auto& s : f.segments()) {
            const double x = s.x[5];
            if (x >= f.x1()) continue;
            EXPECT_NEAR(f.value(x - 1e-10), f.value(x + 1e-10), 1e-8);
            EXPECT_NEAR(f.derivative(x - 1e-10, 1), f.derivative(x + 1e-10, 1), 1e-6);
        }
    }
}

TEST(Millard2012Curves, RejectsInconsistentParameters) {
    EXPECT_THROW(mi::activeForceLengthCurve(0.8, 0.7, 1.8, 0.1, 0.8), std::invalid_argument);
    EXPECT_THROW(mi::forceVelocityCurve(0.9, 0.0, 0.25, 5.0, 0.0, 0.15, 0.6, 0.9),
                 std::invalid_argument);
    EXPECT_THROW(mi::fiberForceLengthCurve(0.0, 0.7, 0.2, 1.0, 0.75), std::invalid_argument);
    EXPECT_THROW(mi::tendonForceLengthCurve(0.049, 10.0, 2.0 / 3.0, 0.5), std::invalid_argument);
}

namespace {
MuscleSpec millardSpec() {
    MuscleSpec s = defaultMuscleSpec(MuscleModel::Millard2012Equilibrium);
    s.name = "m";
    s.maxIsometricForce = 1000;
    s.optimalFiberLength = 0.1;
    s.tendonSlackLength = 0.2;
    s.pennationAngleAtOptimal = 0.3;
    return s;
}
}  // namespace

TEST(Millard2012Muscle, OpenSimParameterAdjustments) {
    MuscleSpec s = millardSpec();
    Millard2012Muscle damped(s);
    EXPECT_TRUE(damped.usesFiberDamping());
    EXPECT_EQ(damped.activeForceLength().value(0.2), 0.0);  // damped: f_L minimum -> 0
    s.fiberDamping = 0.0005;  // below 0.001: the classic undamped model
    Millard2012Muscle undamped(s);
    EXPECT_FALSE(undamped.usesFiberDamping());
    EXPECT_EQ(undamped.activeForceLength().value(0.2), 0.1);
    EXPECT_NEAR(undamped.forceVelocity().derivative(-1.5, 1), 0.125, 1e-15);  // half the near slope
    EXPECT_NEAR(damped.minimumFiberLength(),
                std::max(0.4441 * 0.1, 0.1 * std::sin(0.3) / std::sin(std::acos(0.1))), 1e-15);
}

TEST(Millard2012Muscle, StaticEquilibriumAndDampedVelocity) {
    MuscleSpec s = millardSpec();
    for (bool rigid : {false, true}) {
        s.ignoreTendonCompliance = rigid;
        Millard2012Muscle m(s);
        for (double a : {0.05, 0.5, 1.0}) {
            for (double lMT : {0.27, 0.30, 0.33}) {
                EquilibriumResult r = m.equilibrium(a, lMT, 0.0);
                ASSERT_NE(r.status, EquilibriumStatus::Failed) << r.message;
                const MuscleState& st = r.state;
                EXPECT_NEAR(st.fiberLength * std::cos(st.pennationAngle) + st.tendonLength, lMT,
                            1e-15);
                EXPECT_NEAR(st.fiberForceAlongTendon, st.tendonForce, rigid ? 1e-9 : 2e-5);
                if (rigid) EXPECT_NEAR(st.tendonLength, 0.2, 1e-15);
                // With a lengthening MTU the damped fiber velocity balances the forces exactly.
                const MuscleState moving = m.state(a, lMT, 0.1, r.fiberStateValue);
                EXPECT_NEAR(moving.fiberForceAlongTendon, moving.tendonForce, 1e-10 * 1000 * 2);
                if (!rigid) EXPECT_NEAR(moving.tendonForce, st.tendonForce, 1e-12);
            }
        }
    }
}

TEST(Millard2012Muscle, VelocityDependentEquilibriumOption) {
    Millard2012Muscle m(millardSpec());
    EquilibriumOptions opt;
    opt.millardSolveForVelocity = true;
    const EquilibriumResult st = m.equilibrium(0.5, 0.3, 0.3),
                            dyn = m.equilibrium(0.5, 0.3, 0.3, opt);
    ASSERT_EQ(dyn.status, EquilibriumStatus::Converged);
    EXPECT_GT(dyn.state.fiberVelocity, 0.0);
    EXPECT_NE(st.fiberStateValue, dyn.fiberStateValue);
}
