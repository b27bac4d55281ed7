#include "neuromech/muscle/millard2012.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "muscle_numerics.hpp"
#include "neuromech/core/error.hpp"
#include "neuromech/muscle/activation.hpp"
#include "neuromech/muscle/fiber_equilibrium.hpp"

namespace neuromech {
namespace millard2012 {

namespace {

// d^k/du^k of the quintic Bezier polynomial with control values p at u (k = 0..3), from the
// Bernstein form: n!/(n-k)! sum_i (Delta^k p)_i B_i^{n-k}(u).
double bezier(const std::array<double, 6>& p, double u, int k) {
    double d[6];
    for (int i = 0; i < 6; ++i) d[i] = p[i];
    int n = 5;
    double factor = 1.0;
    for (int j = 0; j < k; ++j) {
        for (int i = 0; i < n; ++i) d[i] = d[i + 1] - d[i];
        factor *= n;
        --n;
    }
    if (n < 0) return 0.0;
    // de Casteljau on the n+1 differenced points.
    const double w = 1.0 - u;
    for (int r = 1; r <= n; ++r)
        for (int i = 0; i <= n - r; ++i) d[i] = w * d[i] + u * d[i + 1];
    return factor * d[0];
}

// OpenSim's SmoothSegmentedFunctionFactory::scaleCurviness.
double scaleCurviness(double c) { return 0.1 + 0.8 * c; }

void check(bool ok, const char* curve, const std::string& what) {
    if (!ok) fail(curve, ": ", what);
}

}  // namespace

BezierSegment cornerControlPoints(double x0, double y0, double dydx0, double x1, double y1,
                                  double dydx1, double curviness) {
    if (!(curviness >= 0 && curviness <= 1))
        fail("Bezier corner: curviness must be in [0, 1], found ", curviness);
    // Intersection of the two tangent lines.
    double xC = 0;
    if (std::abs(dydx0 - dydx1) > numerics::kSqrtEps)
        xC = (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1);
    else
        xC = (x1 + x0) / 2;
    const double yC = (xC - x1) * dydx1 + y1;
    // A C-shaped corner: the chord is longer than either end's distance to the intersection.
    const double a = (xC - x0) * (xC - x0) + (yC - y0) * (yC - y0);
    const double b = (xC - x1) * (xC - x1) + (yC - y1) * (yC - y1);
    const double c = (x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0);
    if (!(c > a && c > b))
        fail("Bezier corner from (", x0, ", ", y0, ") slope ", dydx0, " to (", x1, ", ", y1,
             ") slope ", dydx1, " is not C-shaped (inconsistent curve parameters)");
    const double x0m = x0 + curviness * (xC - x0), y0m = y0 + curviness * (yC - y0);
    const double x1m = x1 + curviness * (xC - x1), y1m = y1 + curviness * (yC - y1);
    BezierSegment s;
    s.x = {x0, x0m, x0m, x1m, x1m, x1};
    s.y = {y0, y0m, y0m, y1m, y1m, y1};
    return s;
}

SmoothSegmentedCurve::SmoothSegmentedCurve(std::vector<BezierSegment> segments, double x0,
                                           double x1, double y0, double y1, double dydx0,
                                           double dydx1)
    : segments_(std::move(segments)),
      x0_(x0),
      x1_(x1),
      y0_(y0),
      y1_(y1),
      dydx0_(dydx0),
      dydx1_(dydx1) {}

int SmoothSegmentedCurve::segmentOf(double x) const {
    const int n = static_cast<int>(segments_.size());
    for (int i = 0; i < n; ++i)
        if (x >= segments_[i].x[0] && x < segments_[i].x[5]) return i;
    if (n > 0 && x == segments_[n - 1].x[5]) return n - 1;
    fail("SmoothSegmentedCurve: x = ", x, " is not within the Bezier segments");
}

// OpenSim's calcU solves x(u) = x by Newton's method to |x(u) - x| <= 100 eps from a spline
// guess; here Newton from the chord guess, safeguarded by bisection (x(u) is monotonic).
double SmoothSegmentedCurve::parameterOf(double x, const BezierSegment& s) const {
    constexpr double tol = std::numeric_limits<double>::epsilon() * 1e2;
    double lo = 0.0, hi = 1.0;
    const double span = s.x[5] - s.x[0];
    double u = span > 0 ? (x - s.x[0]) / span : 0.5;
    u = std::min(1.0, std::max(0.0, u));
    double f = bezier(s.x, u, 0) - x;
    for (int iter = 0; iter < 100 && std::abs(f) > tol * 0.01; ++iter) {
        if (f > 0)
            hi = u;
        else
            lo = u;
        const double df = bezier(s.x, u, 1);
        double next = (df > 0) ? u - f / df : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (next == u) break;
        u = next;
        f = bezier(s.x, u, 0) - x;
        if (hi - lo < 1e-300) break;
    }
    if (!(std::abs(f) <= tol)) fail("SmoothSegmentedCurve: no Bezier parameter for x = ", x);
    return u;
}

double SmoothSegmentedCurve::derivative(double x, int order) const {
    if (x < x0_) return order == 0 ? y0_ + dydx0_ * (x - x0_) : (order == 1 ? dydx0_ : 0.0);
    if (x > x1_) return order == 0 ? y1_ + dydx1_ * (x - x1_) : (order == 1 ? dydx1_ : 0.0);
    const BezierSegment& s = segments_[segmentOf(x)];
    const double u = parameterOf(x, s);
    if (order == 0) return bezier(s.y, u, 0);
    const double dx = bezier(s.x, u, 1), dy = bezier(s.y, u, 1);
    if (order == 1) return dy / dx;
    if (order == 2) {
        const double d2x = bezier(s.x, u, 2), d2y = bezier(s.y, u, 2);
        return (d2y * dx - dy * d2x) / (dx * dx * dx);
    }
    fail("SmoothSegmentedCurve: derivative order ", order, " not supported (0, 1 or 2)");
}

void SmoothSegmentedCurve::valueAndDerivative(double x, double& y, double& dydx) const {
    if (x < x0_) {
        y = y0_ + dydx0_ * (x - x0_);
        dydx = dydx0_;
        return;
    }
    if (x > x1_) {
        y = y1_ + dydx1_ * (x - x1_);
        dydx = dydx1_;
        return;
    }
    const BezierSegment& s = segments_[segmentOf(x)];
    const double u = parameterOf(x, s);
    y = bezier(s.y, u, 0);
    dydx = bezier(s.y, u, 1) / bezier(s.x, u, 1);
}

// OpenSim SmoothSegmentedFunctionFactory::createFiberActiveForceLengthCurve(x0, x1, 1, x3, ylow,
// dydx, curviness = 1): Millard et al. (2013).
SmoothSegmentedCurve activeForceLengthCurve(double x0, double x1, double x3, double ylow,
                                            double dydx) {
    const char* who = "ActiveForceLengthCurve";
    const double x2 = 1.0;
    const double rootEps = numerics::kSqrtEps;
    check(x0 >= 0 && x1 > x0 + rootEps && x2 > x1 + rootEps && x3 > x2 + rootEps, who,
          message("need 0 <= min_norm_active_fiber_length (", x0,
                  ") < transition_norm_fiber_length (", x1,
                  ") < 1 < max_norm_active_fiber_length (", x3, ")"));
    check(ylow >= 0, who, message("minimum_value must be >= 0, found ", ylow));
    const double dydxMax = (1 - ylow) / (x2 - x1);
    check(dydx >= 0 && dydx < dydxMax, who,
          message("shallow_ascending_slope must be in [0, ", dydxMax, "), found ", dydx));
    const double c = scaleCurviness(1.0);
    const double xDelta = 0.05 * x2;  // half the width of the sarcomere plateau
    const double xs = x2 - xDelta;
    const double y0 = 0, dydx0 = 0;
    const double y1 = 1 - dydx * (xs - x1);
    const double dydx01 = 1.25 * (y1 - y0) / (x1 - x0);
    const double x01 = x0 + 0.5 * (x1 - x0);
    const double y01 = y0 + 0.5 * (y1 - y0);
    const double x1s = x1 + 0.5 * (xs - x1);
    const double y1s = y1 + 0.5 * (1 - y1);
    const double dydx1s = dydx;
    const double y2 = 1, dydx2 = 0;
    const double y3 = 0, dydx3 = 0;
    const double x23 = (x2 + xDelta) + 0.5 * (x3 - (x2 + xDelta));
    const double y23 = y2 + 0.5 * (y3 - y2);
    const double dydx23 = (y3 - y2) / ((x3 - xDelta) - (x2 + xDelta));
    std::vector<BezierSegment> s = {cornerControlPoints(x0, ylow, dydx0, x01, y01, dydx01, c),
                                    cornerControlPoints(x01, y01, dydx01, x1s, y1s, dydx1s, c),
                                    cornerControlPoints(x1s, y1s, dydx1s, x2, y2, dydx2, c),
                                    cornerControlPoints(x2, y2, dydx2, x23, y23, dydx23, c),
                                    cornerControlPoints(x23, y23, dydx23, x3, ylow, dydx3, c)};
    return SmoothSegmentedCurve(std::move(s), x0, x3, ylow, ylow, 0, 0);
}

namespace {
std::vector<BezierSegment> fvSegments(double fmaxE, double dydxC, double dydxNearC, double dydxIso,
                                      double dydxE, double dydxNearE, double cC, double cE) {
    const double xC = -1, yC = 0;
    const double xNearC = -0.9;
    const double yNearC = yC + 0.5 * dydxNearC * (xNearC - xC) + 0.5 * dydxC * (xNearC - xC);
    const double xIso = 0, yIso = 1;
    const double xE = 1, yE = fmaxE;
    const double xNearE = 0.9;
    const double yNearE = yE + 0.5 * dydxNearE * (xNearE - xE) + 0.5 * dydxE * (xNearE - xE);
    return {cornerControlPoints(xC, yC, dydxC, xNearC, yNearC, dydxNearC, cC),
            cornerControlPoints(xNearC, yNearC, dydxNearC, xIso, yIso, dydxIso, cC),
            cornerControlPoints(xIso, yIso, dydxIso, xNearE, yNearE, dydxNearE, cE),
            cornerControlPoints(xNearE, yNearE, dydxNearE, xE, yE, dydxE, cE)};
}
void checkFv(const char* who, double fmaxE, double dydxC, double dydxNearC, double dydxIso,
             double dydxE, double dydxNearE, double concCurviness, double eccCurviness,
             bool inverse) {
    check(fmaxE > 1.0, who,
          message("max_eccentric_velocity_force_multiplier must be > 1, found ", fmaxE));
    if (inverse)
        check(dydxC > numerics::kSignificantReal && dydxC < 1, who,
              message("concentric slope at vmax must be in (0, 1), found ", dydxC));
    else
        check(dydxC >= 0.0 && dydxC < 1, who,
              message("concentric_slope_at_vmax must be in [0, 1), found ", dydxC));
    check(dydxNearC > dydxC && dydxNearC <= 1, who,
          message("concentric_slope_near_vmax must be in (concentric_slope_at_vmax, 1], found ",
                  dydxNearC));
    check(dydxIso > 1, who, message("isometric_slope must be > 1, found ", dydxIso));
    if (inverse)
        check(dydxE > numerics::kSignificantReal && dydxE < fmaxE - 1, who,
              message("eccentric slope at vmax must be in (0, ", fmaxE - 1, "), found ", dydxE));
    else
        check(dydxE >= 0.0 && dydxE < fmaxE - 1, who,
              message("eccentric_slope_at_vmax must be in [0, ", fmaxE - 1, "), found ", dydxE));
    check(dydxNearE >= dydxE && dydxNearE < fmaxE - 1, who,
          message("eccentric_slope_near_vmax must be in [eccentric_slope_at_vmax, ", fmaxE - 1,
                  "), found ", dydxNearE));
    check(concCurviness >= 0 && concCurviness <= 1, who,
          message("concentric_curviness must be in [0, 1], found ", concCurviness));
    check(eccCurviness >= 0 && eccCurviness <= 1, who,
          message("eccentric_curviness must be in [0, 1], found ", eccCurviness));
}
}  // namespace

// OpenSim createFiberForceVelocityCurve: Millard et al. (2013).
SmoothSegmentedCurve forceVelocityCurve(double fmaxE, double dydxC, double dydxNearC,
                                        double dydxIso, double dydxE, double dydxNearE,
                                        double concCurviness, double eccCurviness) {
    checkFv("ForceVelocityCurve", fmaxE, dydxC, dydxNearC, dydxIso, dydxE, dydxNearE, concCurviness,
            eccCurviness, false);
    auto s = fvSegments(fmaxE, dydxC, dydxNearC, dydxIso, dydxE, dydxNearE,
                        scaleCurviness(concCurviness), scaleCurviness(eccCurviness));
    return SmoothSegmentedCurve(std::move(s), -1, 1, 0, fmaxE, dydxC, dydxE);
}

// OpenSim createFiberForceVelocityInverseCurve: the same segments with x and y swapped.
SmoothSegmentedCurve forceVelocityInverseCurve(double fmaxE, double dydxC, double dydxNearC,
                                               double dydxIso, double dydxE, double dydxNearE,
                                               double concCurviness, double eccCurviness) {
    checkFv("ForceVelocityInverseCurve", fmaxE, dydxC, dydxNearC, dydxIso, dydxE, dydxNearE,
            concCurviness, eccCurviness, true);
    auto s = fvSegments(fmaxE, dydxC, dydxNearC, dydxIso, dydxE, dydxNearE,
                        scaleCurviness(concCurviness), scaleCurviness(eccCurviness));
    for (BezierSegment& b : s) std::swap(b.x, b.y);
    return SmoothSegmentedCurve(std::move(s), 0, fmaxE, -1, 1, 1 / dydxC, 1 / dydxE);
}

// OpenSim createFiberForceLengthCurve: Millard et al. (2013).
SmoothSegmentedCurve fiberForceLengthCurve(double eZero, double eIso, double kLow, double kIso,
                                           double curviness) {
    const char* who = "FiberForceLengthCurve";
    check(eIso > eZero, who,
          message("strain_at_one_norm_force (", eIso, ") must be > strain_at_zero_force (", eZero,
                  ")"));
    check(kIso > 1.0 / (eIso - eZero), who,
          message("stiffness_at_one_norm_force must be > 1/(strain_at_one_norm_force - "
                  "strain_at_zero_force) = ",
                  1.0 / (eIso - eZero), ", found ", kIso));
    check(kLow > 0.0 && kLow < 1 / (eIso - eZero), who,
          message("stiffness_at_low_force must be in (0, ", 1 / (eIso - eZero), "), found ", kLow));
    check(curviness >= 0 && curviness <= 1, who,
          message("curviness must be in [0, 1], found ", curviness));
    const double c = scaleCurviness(curviness);
    const double xZero = 1 + eZero, yZero = 0;
    const double xIso = 1 + eIso, yIso = 1;
    const double deltaX = std::min(0.1 * (1.0 / kIso), 0.1 * (xIso - xZero));
    const double xLow = xZero + deltaX;
    const double xFoot = xZero + 0.5 * (xLow - xZero);
    const double yFoot = 0;
    const double yLow = yFoot + kLow * (xLow - xFoot);
    std::vector<BezierSegment> s = {cornerControlPoints(xZero, yZero, 0, xLow, yLow, kLow, c),
                                    cornerControlPoints(xLow, yLow, kLow, xIso, yIso, kIso, c)};
    return SmoothSegmentedCurve(std::move(s), xZero, xIso, yZero, yIso, 0.0, kIso);
}

// OpenSim createTendonForceLengthCurve: Millard et al. (2013).
SmoothSegmentedCurve tendonForceLengthCurve(double eIso, double kIso, double fToe,
                                            double curviness) {
    const char* who = "TendonForceLengthCurve";
    check(eIso > 0, who, message("strain_at_one_norm_force must be > 0, found ", eIso));
    check(fToe > 0 && fToe < 1, who,
          message("norm_force_at_toe_end must be in (0, 1), found ", fToe));
    check(kIso > 1 / eIso, who,
          message("stiffness_at_one_norm_force must be > 1/strain_at_one_norm_force = ", 1 / eIso,
                  ", found ", kIso));
    check(curviness >= 0 && curviness <= 1, who,
          message("curviness must be in [0, 1], found ", curviness));
    const double c = scaleCurviness(curviness);
    const double x0 = 1.0, y0 = 0, dydx0 = 0;
    const double xIso = 1.0 + eIso, yIso = 1, dydxIso = kIso;
    const double yToe = fToe;
    const double xToe = (yToe - 1) / kIso + xIso;
    const double xFoot = 1.0 + (xToe - 1.0) / 10.0, yFoot = 0;
    const double yToeMid = yToe * 0.5;
    const double xToeMid = (yToeMid - yIso) / kIso + xIso;
    const double dydxToeMid = (yToeMid - yFoot) / (xToeMid - xFoot);
    const double xToeCtrl = xFoot + 0.5 * (xToeMid - xFoot);
    const double yToeCtrl = yFoot + dydxToeMid * (xToeCtrl - xFoot);
    std::vector<BezierSegment> s = {
        cornerControlPoints(x0, y0, dydx0, xToeCtrl, yToeCtrl, dydxToeMid, c),
        cornerControlPoints(xToeCtrl, yToeCtrl, dydxToeMid, xToe, yToe, dydxIso, c)};
    return SmoothSegmentedCurve(std::move(s), x0, xToe, y0, yToe, dydx0, dydxIso);
}

}  // namespace millard2012

using namespace millard2012;

namespace {
constexpr double kMinDamping = 0.001;  // OpenSim MIN_NONZERO_DAMPING_COEFFICIENT
}

Millard2012Muscle::Millard2012Muscle(const MuscleSpec& sp) : spec_(sp) {
    const MuscleSpec& s = spec_;
    const std::string who = message("Millard2012EquilibriumMuscle '", s.name, "': ");
    try {
        if (!(s.fiberDamping >= 0)) fail("fiber_damping must be >= 0, found ", s.fiberDamping);
        useDamping_ = s.fiberDamping >= kMinDamping;
        damping_ = useDamping_ ? s.fiberDamping : 0.0;
        double conAtVmax = s.forceVelocityConcentricSlopeAtVmax;
        double eccAtVmax = s.forceVelocityEccentricSlopeAtVmax;
        const double conNear = s.forceVelocityConcentricSlopeNearVmax;
        const double eccNear = s.forceVelocityEccentricSlopeNearVmax;
        if (conNear < numerics::kSqrtEps)
            fail("ForceVelocityCurve concentric_slope_near_vmax must be >= 1.49e-8, found ",
                 conNear);
        if (eccNear < numerics::kSqrtEps)
            fail("ForceVelocityCurve eccentric_slope_near_vmax must be >= 1.49e-8, found ",
                 eccNear);
        double falMin = s.activeForceLengthMinimumValue;
        minActivation_ = s.minimumActivation;
        if (!s.ignoreTendonCompliance && !useDamping_) {
            // Classic (undamped) Hill model with an elastic tendon: a, f_L and f_V must stay
            // away from zero for the force-velocity inverse.
            if (s.minimumActivation < 0.01)
                fail(
                    "minimum_activation must be >= 0.01 for the undamped model with an elastic "
                    "tendon, found ",
                    s.minimumActivation);
            falMin = std::max(falMin, 0.1);
            if (conAtVmax < conNear * 0.5) conAtVmax = conNear * 0.5;
            if (eccAtVmax < eccNear * 0.5) eccAtVmax = eccNear * 0.5;
        } else {
            if (minActivation_ > 1.0) minActivation_ = 1.0;  // OpenSim clamps to [0, 1]
            if (falMin > 0.0) falMin = 0.0;
            if (conAtVmax > 0.) conAtVmax = 0.;
            if (eccAtVmax > 0.) eccAtVmax = 0.;
            if (minActivation_ < 0.0)
                fail("minimum_activation must be >= 0, found ", minActivation_);
        }
        fal_ = activeForceLengthCurve(s.activeForceLengthMinNormActiveFiberLength,
                                      s.activeForceLengthTransitionNormFiberLength,
                                      s.activeForceLengthMaxNormActiveFiberLength, falMin,
                                      s.activeForceLengthShallowAscendingSlope);
        fv_ = forceVelocityCurve(s.forceVelocityMaxEccentricMultiplier, conAtVmax, conNear,
                                 s.forceVelocityIsometricSlope, eccAtVmax, eccNear,
                                 s.forceVelocityConcentricCurviness,
                                 s.forceVelocityEccentricCurviness);
        fvInv_ = forceVelocityInverseCurve(s.forceVelocityMaxEccentricMultiplier, conNear * 0.5,
                                           conNear, s.forceVelocityIsometricSlope, eccNear * 0.5,
                                           eccNear, s.forceVelocityConcentricCurviness,
                                           s.forceVelocityEccentricCurviness);
        fpe_ = fiberForceLengthCurve(
            s.fiberForceLengthStrainAtZeroForce, s.fiberForceLengthStrainAtOneNormForce,
            s.fiberForceLengthStiffnessAtLowForce, s.fiberForceLengthStiffnessAtOneNormForce,
            s.fiberForceLengthCurviness);
        fse_ = tendonForceLengthCurve(
            s.tendonStrainAtOneNormForce, s.tendonForceLengthStiffnessAtOneNormForce,
            s.tendonForceLengthNormForceAtToeEnd, s.tendonForceLengthCurviness);
        pennation_ = FixedWidthPennation(s.optimalFiberLength, s.pennationAngleAtOptimal,
                                         s.maximumPennationAngle);
        if (!s.ignoreActivationDynamics) {
            if (s.activationTimeConstant < numerics::kSignificantReal)
                fail("activation_time_constant must be > 0, found ", s.activationTimeConstant);
            if (s.deactivationTimeConstant < numerics::kSignificantReal)
                fail("deactivation_time_constant must be > 0, found ", s.deactivationTimeConstant);
            if (minActivation_ < 0 || minActivation_ > 1.0 - numerics::kSignificantReal)
                fail("minimum_activation must be in [0, 1), found ", minActivation_);
        }
    } catch (const std::invalid_argument& e) {
        fail(who, e.what());
    }
    minFiberLength_ =
        std::max(numerics::kSignificantReal,
                 std::max(s.activeForceLengthMinNormActiveFiberLength * s.optimalFiberLength,
                          pennation_.minFiberLength));
}

double Millard2012Muscle::activationDerivative(double u, double a) const {
    if (spec_.ignoreActivationDynamics) return 0.0;
    return firstOrderActivationDerivative(u, a, spec_.activationTimeConstant,
                                          spec_.deactivationTimeConstant, minActivation_);
}

// OpenSim's calcDampedNormFiberVelocity: Newton's method on the damped force balance
// (a f_L f_V(v) + f_PE + beta v) cos(alpha) = f_T from an undamped guess.
double Millard2012Muscle::dampedNormFiberVelocity(double fiso, double a, double fal, double fpe,
                                                  double fse, double cosPhi, double& fv) const {
    const double beta = damping_;
    const int maxIter = 20;
    const double tol = std::max(1.0e-10 * fiso, numerics::kSignificantReal * 100);
    double err = 1.0e10;
    int iter = 0;
    fv = (fse / std::max(cosPhi, 0.01) - fpe) / (std::max(a, 0.01) * std::max(fal, 0.01));
    double v = fvInv_.value(fv);
    v = std::min(1.0, std::max(-1.0, v));
    int nudge = 0;
    while (std::abs(err) > tol && iter < maxIter) {
        double dfv = 0;
        fv_.valueAndDerivative(v, fv, dfv);
        const double fiberForce = fiso * (a * fal * fv) + (fiso * fpe + fiso * beta * v);
        err = fiberForce * cosPhi - fse * fiso;
        const double derr = fiso * (a * fal * dfv + beta) * cosPhi;
        if (std::abs(err) > tol && std::abs(derr) > numerics::kSignificantReal) {
            v += -err / derr;
        } else if (std::abs(derr) < numerics::kSignificantReal) {
            // OpenSim perturbs by a random amount in [-0.05, 0.05]; deterministic here.
            v += ((nudge++ % 2) ? -0.05 : 0.05) * 0.5;
        }
        ++iter;
    }
    if (!(std::abs(err) <= tol))
        throw std::runtime_error("the damped fiber velocity did not converge");
    return v;
}

MuscleState Millard2012Muscle::state(double activation, double lMT, double vMT,
                                     double fiberLength) const {
    const MuscleSpec& s = spec_;
    const FixedWidthPennation& pm = pennation_;
    const double fiso = s.maxIsometricForce, ofl = s.optimalFiberLength, tsl = s.tendonSlackLength;
    const double vmax = s.maxContractionVelocity;
    const bool rigid = s.ignoreTendonCompliance;
    MuscleState m;
    // Length level.
    const double lce = rigid ? pm.fiberLength(lMT, tsl) : fiberLength;
    m.fiberLength = std::max(lce, minFiberLength_);
    m.normFiberLength = m.fiberLength / ofl;
    m.pennationAngle = pm.pennationAngle(m.fiberLength);
    const double cosphi = std::cos(m.pennationAngle), sinphi = std::sin(m.pennationAngle);
    m.fiberLengthAlongTendon = m.fiberLength * cosphi;
    m.tendonLength = lMT - m.fiberLength * cosphi;
    m.normTendonLength = m.tendonLength / tsl;
    double dfpe = 0, dfal = 0;
    fpe_.valueAndDerivative(m.normFiberLength, m.passiveForceMultiplier, dfpe);
    fal_.valueAndDerivative(m.normFiberLength, m.activeForceLengthMultiplier, dfal);
    const double fal = m.activeForceLengthMultiplier, fpe = m.passiveForceMultiplier;
    // Velocity level.
    double fse = numerics::kNaN, dfse = 0;
    if (!rigid) fse_.valueAndDerivative(m.normTendonLength, fse, dfse);
    const double a = clampActivation(activation, minActivation_);
    double dlce = 0, dlceN = 0, fv = 1.0;
    if (rigid) {
        if (!(m.tendonLength < tsl - numerics::kSignificantReal)) {
            dlce = (vMT - 0.0) * cosphi;
            dlceN = dlce / (ofl * vmax);
            fv = fv_.value(dlceN);
        }
    } else if (!useDamping_) {
        if (!(cosphi > numerics::kSignificantReal))
            fail("Millard2012EquilibriumMuscle '", s.name,
                 "': pennation angle is 90 degrees (singular)");
        if (!(a > numerics::kSignificantReal))
            fail("Millard2012EquilibriumMuscle '", s.name, "': activation is 0 (singular)");
        if (!(fal > numerics::kSignificantReal))
            fail("Millard2012EquilibriumMuscle '", s.name,
                 "': active force-length is 0 (singular)");
        fv = (fse / cosphi - fpe) / (a * fal);
        dlceN = fvInv_.value(fv);
        dlce = dlceN * vmax * ofl;
    } else {
        try {
            dlceN = dampedNormFiberVelocity(fiso, a, fal, fpe, fse, cosphi, fv);
        } catch (const std::runtime_error& e) {
            fail("Millard2012EquilibriumMuscle '", s.name, "': ", e.what(), " (fiber length ",
                 m.fiberLength, ", activation ", a, ")");
        }
        dlce = dlceN * ofl * vmax;
    }
    double dphi = pm.pennationAngularVelocity(std::tan(m.pennationAngle), m.fiberLength, dlce);
    double dlceAT = dlce * cosphi - m.fiberLength * sinphi * dphi;
    double dtl = rigid ? 0.0 : vMT - dlce * cosphi + m.fiberLength * sinphi * dphi;
    if ((m.fiberLength <= minFiberLength_ && dlce <= 0) || m.fiberLength < minFiberLength_) {
        dlce = dlceN = dlceAT = dphi = 0.0;
        dtl = vMT;
        fv = 1.0;
        m.fiberClamped = true;
    }
    m.fiberVelocity = dlce;
    m.normFiberVelocity = dlceN;
    m.fiberVelocityAlongTendon = dlceAT;
    m.pennationAngularVelocity = dphi;
    m.tendonVelocity = dtl;
    m.forceVelocityMultiplier = fv;
    // Dynamics level.
    m.activation = a;
    if (!(m.fiberLength > numerics::kSignificantReal))
        fail("Millard2012EquilibriumMuscle '", s.name, "': fiber length 0 (singular)");
    if (!(cosphi > numerics::kSignificantReal))
        fail("Millard2012EquilibriumMuscle '", s.name,
             "': pennation angle is 90 degrees (singular)");
    double fm = 0, aFm = 0, p1 = 0, p2 = 0, pFm = 0, fmAT = 0;
    if (!m.fiberClamped) {
        aFm = fiso * (a * fal * fv);
        p1 = fiso * fpe;
        p2 = fiso * damping_ * dlceN;
        pFm = p1 + p2;
        fm = aFm + pFm;
        if (rigid && fm < 0) {
            fm = 0.0;
            p2 = -aFm - p1;
            pFm = p1 + p2;
        }
        fmAT = fm * cosphi;
    }
    const double ft = rigid ? fmAT / fiso : fse;
    m.activeFiberForce = aFm;
    m.passiveFiberForce = pFm;
    m.fiberDampingForce = p2;
    m.fiberForce = fm;
    m.fiberForceAlongTendon = fmAT;
    m.normTendonForce = ft;
    m.tendonForce = ft * fiso;
    return m;
}

// OpenSim's Millard2012EquilibriumMuscle::estimateMuscleFiberState, step for step.
EquilibriumResult Millard2012Muscle::equilibrium(double activation, double lMT, double vMT,
                                                 const EquilibriumOptions& options) const {
    EquilibriumResult r;
    const MuscleSpec& s = spec_;
    auto withState = [&](double lce) {
        try {
            r.state = state(activation, lMT, vMT, lce);
        } catch (const std::exception& e) {
            r.status = EquilibriumStatus::Failed;
            r.message = e.what();
            r.fiberStateValue = numerics::kNaN;
            r.state = numerics::nanState();
        }
    };
    if (s.ignoreTendonCompliance) {
        r.status = EquilibriumStatus::RigidTendon;
        r.residual = 0.0;
        withState(0.0);
        return r;
    }
    const FixedWidthPennation& pm = pennation_;
    const double ma = clampActivation(activation, minActivation_);
    const double ml = lMT;
    const double dml = options.millardSolveForVelocity ? vMT : 0.0;
    const bool staticSolution =
        !options.millardSolveForVelocity || std::abs(dml) < numerics::kSignificantReal;
    const double tsl = s.tendonSlackLength, ofl = s.optimalFiberLength, fiso = s.maxIsometricForce;
    const double vmax = s.maxContractionVelocity, beta = damping_;
    const double tol = std::max(1e-8 * fiso, numerics::kSignificantReal * 10);
    const int maxIter = 200;
    const double minFL = minFiberLength_;
    auto clampFL = [&](double l) { return std::max(l, minFL); };

    double fse = 0, fal = 0, fv = 0, fpe = 0;
    double tl = tsl * 1.01;
    double lce = clampFL(pm.fiberLength(ml, tl));
    double phi = 0, cosphi = 1, sinphi = 0, tlN = tl / tsl, lceN = lce / ofl;
    double dtl = 0, dlce = 0, dlceN = 0;
    double Fm = 0, FmAT = 0, Ft = 0, ferr = std::numeric_limits<double>::max();
    double dFm_dlce = 0, dFmAT_dlce = 0, dFmAT_dlceAT = 0, dFt_d_lce = 0, dFt_d_tl = 0;
    auto fiberForce = [&] { return fiso * (ma * fal * fv) + (fiso * fpe + fiso * beta * dlceN); };
    auto position = [&] {
        phi = pm.pennationAngle(lce);
        cosphi = std::cos(phi);
        sinphi = std::sin(phi);
        tl = ml - lce * cosphi;
        lceN = lce / ofl;
        tlN = tl / tsl;
    };
    auto multipliers = [&] {
        fal = fal_.value(lceN);
        fpe = fpe_.value(lceN);
        fse = fse_.value(tlN);
    };
    auto forceError = [&] {
        Fm = fiberForce();
        FmAT = Fm * cosphi;
        Ft = fse * fiso;
        ferr = FmAT - Ft;
    };
    auto partials = [&] {
        const double dfpe = fpe_.derivative(lceN, 1), dfal = fal_.derivative(lceN, 1);
        dFm_dlce = fiso * (ma * (dfal * (1.0 / ofl)) * fv + dfpe * (1.0 / ofl));
        const double dphi = pm.dPennationDFiberLength(lce);
        dFmAT_dlce = dFm_dlce * cosphi + Fm * (-sinphi * dphi);
        dFmAT_dlceAT = dFmAT_dlce * (1.0 / (cosphi - lce * sinphi * dphi));
        dFt_d_tl = fse_.derivative(tlN, 1) * fiso / tsl;
        dFt_d_lce = dFt_d_tl * (lce * sinphi * dphi - cosphi);
    };
    auto velocity = [&] {
        if (staticSolution) return;
        if (std::abs(dFmAT_dlceAT + dFt_d_tl) > numerics::kSignificantReal && tlN > 1.0)
            dtl = dFmAT_dlceAT / (dFmAT_dlceAT + dFt_d_tl) * dml;
        else
            dtl = dml;
        dlce = (dml - dtl) * cosphi;
        dlceN = dlce / (vmax * ofl);
        fv = fv_.value(dlceN);
    };
    auto initialVelocity = [&] {
        fv = 1.0;
        Fm = fiberForce();
    };
    r = solveFiberEquilibrium(
        {lce, ferr, dFmAT_dlce, dFt_d_lce},
        {position, multipliers, initialVelocity, forceError, partials, velocity},
        {"Millard2012EquilibriumMuscle", s.name, tol, maxIter, minFL, ma});
    if (r.status == EquilibriumStatus::Failed) return r;
    if (r.status == EquilibriumStatus::Converged) lce = clampFL(lce);
    r.fiberStateValue = lce;
    withState(lce);
    return r;
}

}  // namespace neuromech
