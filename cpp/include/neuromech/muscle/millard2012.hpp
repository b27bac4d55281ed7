#pragma once
/// @file millard2012.hpp
/// The Millard et al. (2013) equilibrium muscle as OpenSim's Millard2012EquilibriumMuscle
/// implements it: C2-continuous curves made of quintic Bezier segments (OpenSim's
/// SmoothSegmentedFunction and SmoothSegmentedFunctionFactory), optional fiber damping (the
/// damped model, default) or the classic undamped Hill model, compliant or rigid tendon,
/// constant-thickness pennation and first-order activation dynamics.
// Millard M, Uchida T, Seth A, Delp SL (2013) Flexing computational muscle: modeling and
// simulation of musculotendon dynamics. J Biomech Eng 135:021005.
#include <array>
#include <vector>

#include "neuromech/muscle/muscle_equilibrium.hpp"
#include "neuromech/muscle/muscle_spec.hpp"

namespace neuromech {
namespace millard2012 {

/// Control points of one quintic Bezier segment: x(u) = sum_i B_i^5(u) x_i, y(u) likewise,
/// u in [0, 1].
struct BezierSegment {
    std::array<double, 6> x{}, y{};
};

/// The quintic Bezier "corner" from (x0, y0) with slope dydx0 to (x1, y1) with slope dydx1
/// (OpenSim's SegmentedQuinticBezierToolkit::calcQuinticBezierCornerControlPoints): the two
/// inner control-point pairs sit at fraction `curviness` (in [0, 1]) of the way from each end
/// point to the intersection of the two tangent lines. Throws std::invalid_argument when the
/// tangents do not make a C-shaped corner.
// Millard et al. (2013) appendix; OpenSim SegmentedQuinticBezierToolkit.
BezierSegment cornerControlPoints(double x0, double y0, double dydx0, double x1, double y1,
                                  double dydx1, double curviness);

/// A function y(x) made of quintic Bezier segments, monotonic in x, extrapolated linearly
/// outside [x0, x1] with the end slopes (OpenSim's SmoothSegmentedFunction). The Bezier
/// parameter u of x is found by Newton's method (safeguarded by bisection) to |x(u) - x| <=
/// 100 eps, as OpenSim's calcU. C2 inside, C1 at the domain ends.
class SmoothSegmentedCurve {
  public:
    SmoothSegmentedCurve() = default;
    SmoothSegmentedCurve(std::vector<BezierSegment> segments, double x0, double x1, double y0,
                         double y1, double dydx0, double dydx1);
    /// y(x).
    double value(double x) const { return derivative(x, 0); }
    /// d^order y / dx^order for order 0, 1 or 2.
    double derivative(double x, int order) const;
    /// y(x) and dy/dx(x) with one parameter solve.
    void valueAndDerivative(double x, double& y, double& dydx) const;
    double x0() const { return x0_; }
    double x1() const { return x1_; }
    const std::vector<BezierSegment>& segments() const { return segments_; }

  private:
    std::vector<BezierSegment> segments_;
    double x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0, dydx0_ = 0, dydx1_ = 0;
    int segmentOf(double x) const;
    double parameterOf(double x, const BezierSegment& s) const;
};

/// Active force-length f_L(l) of normalized fiber length l (OpenSim ActiveForceLengthCurve;
/// SmoothSegmentedFunctionFactory::createFiberActiveForceLengthCurve with l2 = 1, curviness 1):
/// five segments from (l0, minValue) up a steep then a shallow ascending limb through the
/// transition length l1, a plateau of 1 at l = 1, down to (l3, minValue). Domain: l real
/// (constant minValue outside [l0, l3]). Range: [minValue, 1], f_L(1) = 1.
// Millard et al. (2013) Fig. 3; Gollapudi & Lin (2009) sarcomere data.
SmoothSegmentedCurve activeForceLengthCurve(double minActiveNormFiberLength,
                                            double transitionNormFiberLength,
                                            double maxActiveNormFiberLength, double minimumValue,
                                            double shallowAscendingSlope);

/// Force-velocity f_V(v) of normalized fiber velocity v (OpenSim ForceVelocityCurve;
/// createFiberForceVelocityCurve): through (-1, 0) with slope dydxC, (-0.9, ...) with slope
/// dydxNearC, (0, 1) with slope dydxIso, (0.9, ...) with slope dydxNearE and (1, fmaxE) with
/// slope dydxE; linear beyond |v| = 1. Domain: v real. Range: real, f_V(0) = 1.
// Millard et al. (2013) Fig. 4.
SmoothSegmentedCurve forceVelocityCurve(double fmaxE, double dydxC, double dydxNearC,
                                        double dydxIso, double dydxE, double dydxNearE,
                                        double concCurviness, double eccCurviness);

/// The inverse v(f_V) of forceVelocityCurve with the same control points (x and y swapped;
/// OpenSim ForceVelocityInverseCurve); requires dydxC, dydxE > 0. Domain: f_V real. Range:
/// real, v(1) = 0.
SmoothSegmentedCurve forceVelocityInverseCurve(double fmaxE, double dydxC, double dydxNearC,
                                               double dydxIso, double dydxE, double dydxNearE,
                                               double concCurviness, double eccCurviness);

/// Passive fiber force-length f_PE(l) (OpenSim FiberForceLengthCurve;
/// createFiberForceLengthCurve): 0 up to l = 1 + eZero, a toe of stiffness kLow, reaching 1 at
/// l = 1 + eIso with slope kIso, linear beyond. Domain: l real. Range: [0, inf).
// Millard et al. (2013) Fig. 5.
SmoothSegmentedCurve fiberForceLengthCurve(double strainAtZeroForce, double strainAtOneNormForce,
                                           double stiffnessAtLowForce,
                                           double stiffnessAtOneNormForce, double curviness);

/// Tendon force-length f_T(l_T) of normalized tendon length (OpenSim TendonForceLengthCurve;
/// createTendonForceLengthCurve): 0 up to l_T = 1, a toe up to normalized force fToe, then
/// linear with slope kIso through (1 + eIso, 1). Domain: l_T real. Range: [0, inf).
// Millard et al. (2013) Fig. 6; Maganaris & Paul (2002) tendon data.
SmoothSegmentedCurve tendonForceLengthCurve(double strainAtOneNormForce,
                                            double stiffnessAtOneNormForce,
                                            double normForceAtToeEnd, double curviness);

}  // namespace millard2012

/// A compiled Millard2012EquilibriumMuscle (fiber length the state; none for a rigid tendon).
/// The parameter adjustments of OpenSim's extendFinalizeFromProperties are applied here:
/// fiber_damping below 0.001 selects the undamped (classic Hill) model, which raises the active
/// force-length minimum to 0.1 and the force-velocity end slopes to half their near-end slopes;
/// the damped and rigid-tendon models set the minimum and the end slopes to 0.
class Millard2012Muscle {
  public:
    /// Builds the curves; throws std::invalid_argument naming the property at fault.
    explicit Millard2012Muscle(const MuscleSpec& spec);
    const MuscleSpec& spec() const { return spec_; }
    const FixedWidthPennation& pennation() const { return pennation_; }
    /// max(minimum active fiber length, pennation bound) [m].
    double minimumFiberLength() const { return minFiberLength_; }
    bool usesFiberDamping() const { return useDamping_; }
    /// The activation lower bound in use (adjusted as OpenSim does).
    double minimumActivation() const { return minActivation_; }
    const millard2012::SmoothSegmentedCurve& activeForceLength() const { return fal_; }
    const millard2012::SmoothSegmentedCurve& forceVelocity() const { return fv_; }
    const millard2012::SmoothSegmentedCurve& forceVelocityInverse() const { return fvInv_; }
    const millard2012::SmoothSegmentedCurve& fiberForceLength() const { return fpe_; }
    const millard2012::SmoothSegmentedCurve& tendonForceLength() const { return fse_; }

    /// The state at fiber length `fiberLength` [m] (clamped at the minimum; ignored for a rigid
    /// tendon), as OpenSim's calcMuscleLengthInfo / calcFiberVelocityInfo /
    /// calcMuscleDynamicsInfo. Damped model: the fiber velocity solves
    /// (a f_L f_V(v) + f_PE + beta v) cos(alpha) = f_T by Newton's method (tolerance 1e-10
    /// F_max); throws std::runtime_error if it does not converge. Undamped model:
    /// v = f_V^-1((f_T / cos alpha - f_PE) / (a f_L)).
    MuscleState state(double activation, double mtuLength, double mtuSpeed,
                      double fiberLength) const;
    /// OpenSim's computeFiberEquilibrium (estimateMuscleFiberState): Newton's method on the fiber
    /// length from l_T = 1.01 l_T^slack, tolerance 1e-8 F_max, at most 200 iterations; static
    /// (fiber velocity 0) as OpenSim 4.6 always is, unless options.millardSolveForVelocity (see
    /// EquilibriumOptions).
    EquilibriumResult equilibrium(double activation, double mtuLength, double mtuSpeed,
                                  const EquilibriumOptions& options = {}) const;
    /// da/dt (firstOrderActivationDerivative), 0 when activation dynamics is ignored.
    double activationDerivative(double excitation, double activation) const;

  private:
    MuscleSpec spec_;
    FixedWidthPennation pennation_;
    millard2012::SmoothSegmentedCurve fal_, fv_, fvInv_, fpe_, fse_;
    bool useDamping_ = true;
    double damping_ = 0.1;
    double minActivation_ = 0.01;
    double minFiberLength_ = 0;
    double dampedNormFiberVelocity(double fiso, double a, double fal, double fpe, double fse,
                                   double cosPhi, double& fv) const;
};

}  // namespace neuromech
