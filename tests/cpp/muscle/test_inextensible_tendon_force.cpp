// OpenSim's static-optimization muscle force per unit activation: closed forms of each model's
// rigid-tendon definition (f_L f_V from the curves, f_V inverted back to the fiber velocity for
// Thelen). The comparison with OpenSim itself is in
// tests/python/test_static_optimization_opensim.py.
#include <gtest/gtest.h>

#include <cmath>

#include "neuromech/muscle/degroote2016.hpp"
#include "neuromech/muscle/inextensible_tendon_force.hpp"
#include "neuromech/muscle/millard2012.hpp"
#include "neuromech/muscle/thelen2003.hpp"

using namespace neuromech;

TEST(InextensibleTendonForce, ClosedFormsOfTheThreeModels) {
    MuscleSpec th = defaultMuscleSpec(MuscleModel::Thelen2003);
    th.maxIsometricForce = 800;
    th.optimalFiberLength = 0.12;
    th.tendonSlackLength = 0.2;
    th.pennationAngleAtOptimal = 0.15;
    th.defaultFiberLength = 0.1;
    MuscleSpec mi = defaultMuscleSpec(MuscleModel::Millard2012Equilibrium);
    mi.maxIsometricForce = 600;
    mi.optimalFiberLength = 0.1;
    mi.tendonSlackLength = 0.25;
    MuscleSpec dg = defaultMuscleSpec(MuscleModel::DeGrooteFregly2016);
    dg.maxIsometricForce = 500;
    dg.optimalFiberLength = 0.09;
    dg.tendonSlackLength = 0.3;
    dg.pennationAngleAtOptimal = 0.1;
    InextensibleTendonForce f({th, mi, dg});
    ASSERT_EQ(f.size(), 3);
    for (double lMT : {0.30, 0.31, 0.33}) {
        for (double vMT : {-0.3, 0.0, 0.2}) {
            // Thelen: rigid tendon; F / (F_max f_L cos) = f_V, whose Thelen velocity is v_M.
            const double h = th.optimalFiberLength * std::sin(th.pennationAngleAtOptimal);
            const double lAT0 = lMT - th.tendonSlackLength, lM0 = std::hypot(lAT0, h);
            const double cosA = lAT0 / lM0;
            const double fal =
                thelen2003::activeForceLength(lM0 / th.optimalFiberLength, th.kShapeActive);
            const double fv = f.calc(0, lMT, vMT) / (th.maxIsometricForce * fal * cosA);
            const double vN0 = vMT * cosA / (th.maxContractionVelocity * th.optimalFiberLength);
            EXPECT_NEAR(thelen2003::normFiberVelocity(1.0, fal, fal * fv, th.af, th.flen,
                                                      th.fvLinearExtrapThreshold),
                        vN0, 1e-5);
            if (vMT == 0.0) EXPECT_NEAR(fv, 1.0, 1e-9);
            // Millard (no pennation): F_max f_L((l_MT - l_T^s) / l_opt) f_V(v_MT / (v_max l_opt)).
            Millard2012Muscle mm(mi);
            const double lN = (lMT - mi.tendonSlackLength) / mi.optimalFiberLength;
            const double vN = vMT / (mi.maxContractionVelocity * mi.optimalFiberLength);
            EXPECT_NEAR(f.calc(1, lMT, vMT),
                        mi.maxIsometricForce * mm.activeForceLength().value(lN) *
                            mm.forceVelocity().value(vN),
                        1e-9);
            // De Groote: rigid tendon, l_M = sqrt((l_MT - l_T^s)^2 + w^2), v_M = v_MT cos(alpha).
            const double w = dg.optimalFiberLength * std::sin(dg.pennationAngleAtOptimal);
            const double lAT = lMT - dg.tendonSlackLength, lM = std::hypot(lAT, w);
            const double vM = vMT * lAT / lM / (dg.maxContractionVelocity * dg.optimalFiberLength);
            EXPECT_NEAR(f.calc(2, lMT, vMT),
                        dg.maxIsometricForce *
                            degroote2016::activeForceLength(lM / dg.optimalFiberLength, 1.0) *
                            degroote2016::forceVelocity(vM),
                        1e-9);
        }
    }
    EXPECT_THROW(f.calc(3, 0.3, 0), std::out_of_range);
}
