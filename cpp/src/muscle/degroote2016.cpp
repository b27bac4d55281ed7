#include "neuromech/muscle/degroote2016.hpp"

#include <cmath>
#include <string>

#include "muscle_numerics.hpp"
#include "neuromech/core/error.hpp"
#include "neuromech/muscle/activation.hpp"

namespace neuromech {
namespace degroote2016 {

namespace {
// OpenSim's constants of the curves (De Groote et al. 2016, adjusted to pass through key points).
constexpr double b11 = 0.8150671134243542, b21 = 1.055033428970575, b31 = 0.162384573599574,
                 b41 = 0.063303448465465;
constexpr double b12 = 0.433004984392647, b22 = 0.716775413397760, b32 = -0.029947116970696,
                 b42 = 0.200356847296188;
constexpr double b13 = 0.1, b23 = 1.0, b33 = 0.353553390593274 /* 0.5 sqrt(0.5) */, b43 = 0.0;
constexpr double kPE = 4.0;
constexpr double c1 = 0.200, c2 = 1.0, c3 = 0.200;
constexpr double d1 = -0.3211346127989808, d2 = -8.149, d3 = -0.374, d4 = 0.8825327733249912;

double gaussian(double x, double b1, double b2, double b3, double b4) {
    const double s = b3 + b4 * x;
    return b1 * std::exp(-0.5 * (x - b2) * (x - b2) / (s * s));
}
double gaussianDerivative(double x, double b1, double b2, double b3, double b4) {
    const double s = b3 + b4 * x;
    return b1 * std::exp(-(b2 - x) * (b2 - x) / (2 * s * s)) *
           ((b2 - x) * s + b4 * (b2 - x) * (b2 - x)) / (s * s * s);
}
}  // namespace

// De Groote et al. (2016) supplement eq. S1.
double activeForceLength(double l, double scale) {
    const double x = (l - 1.0) / scale + 1.0;
    return gaussian(x, b11, b21, b31, b41) + gaussian(x, b12, b22, b32, b42) +
           gaussian(x, b13, b23, b33, b43);
}
double activeForceLengthDerivative(double l, double scale) {
    const double x = (l - 1.0) / scale + 1.0;
    return (1.0 / scale) *
           (gaussianDerivative(x, b11, b21, b31, b41) + gaussianDerivative(x, b12, b22, b32, b42) +
            gaussianDerivative(x, b13, b23, b33, b43));
}

// De Groote et al. (2016) supplement eq. S2.
double passiveForceLength(double l, double e0) {
    const double offset = std::exp(kPE * (kMinNormFiberLength - 1.0) / e0);
    return (std::exp(kPE * (l - 1.0) / e0) - offset) / (std::exp(kPE) - offset);
}
double passiveForceLengthDerivative(double l, double e0) {
    const double offset = std::exp(kPE * (kMinNormFiberLength - 1) / e0);
    return (kPE * std::exp((kPE * (l - 1)) / e0)) / (e0 * (std::exp(kPE) - offset));
}

// De Groote et al. (2016) supplement eq. S4.
double forceVelocity(double v) {
    const double t = d2 * v + d3;
    return d1 * std::log(t + std::sqrt(t * t + 1.0)) + d4;
}
double forceVelocityDerivative(double v) {
    const double t = d2 * v + d3;
    return d1 * d2 / std::sqrt(t * t + 1.0);
}
double forceVelocityInverse(double f) { return (std::sinh(1.0 / d1 * (f - d4)) - d3) / d2; }

// De Groote et al. (2016) supplement eq. S3.
double tendonStiffness(double e0) { return std::log((1.0 + c3) / c1) / (1.0 + e0 - c2); }
double tendonForceLength(double lt, double e0) {
    return c1 * std::exp(tendonStiffness(e0) * (lt - c2)) - c3;
}
double tendonForceLengthDerivative(double lt, double e0) {
    const double k = tendonStiffness(e0);
    return c1 * k * std::exp(k * (lt - c2));
}
double tendonForceLengthInverse(double ft, double e0) {
    return std::log((1.0 / c1) * (ft + c3)) / tendonStiffness(e0) + c2;
}

}  // namespace degroote2016

using namespace degroote2016;

DeGroote2016Muscle::DeGroote2016Muscle(const MuscleSpec& sp) : spec_(sp) {
    const MuscleSpec& s = spec_;
    const std::string who = message("DeGrooteFregly2016Muscle '", s.name, "': ");
    auto require = [&](bool ok, const char* prop, const char* what, double v) {
        if (!ok) fail(who, prop, " ", what, ", found ", v);
    };
    require(s.activationTimeConstant > 0, "activation_time_constant", "must be > 0",
            s.activationTimeConstant);
    require(s.deactivationTimeConstant > 0, "deactivation_time_constant", "must be > 0",
            s.deactivationTimeConstant);
    require(s.defaultActivation > 0, "default_activation", "must be > 0", s.defaultActivation);
    require(s.defaultNormalizedTendonForce >= 0 && s.defaultNormalizedTendonForce <= 5,
            "default_normalized_tendon_force", "must be in [0, 5]", s.defaultNormalizedTendonForce);
    require(s.activeForceWidthScale >= 1, "active_force_width_scale", "must be >= 1",
            s.activeForceWidthScale);
    require(s.fiberDamping >= 0, "fiber_damping", "must be >= 0", s.fiberDamping);
    require(s.passiveFiberStrainAtOneNormForce > 0, "passive_fiber_strain_at_one_norm_force",
            "must be > 0", s.passiveFiberStrainAtOneNormForce);
    require(s.tendonStrainAtOneNormForce > 0, "tendon_strain_at_one_norm_force", "must be > 0",
            s.tendonStrainAtOneNormForce);
    require(s.activationDynamicsSmoothing > 0, "activation_dynamics_smoothing", "must be > 0",
            s.activationDynamicsSmoothing);
    require(s.pennationAngleAtOptimal >= 0 &&
                s.pennationAngleAtOptimal <= M_PI / 2.0 - numerics::kSignificantReal,
            "pennation_angle_at_optimal", "must be in [0, pi/2)", s.pennationAngleAtOptimal);
    if (s.tendonComplianceDynamicsMode != "explicit" &&
        s.tendonComplianceDynamicsMode != "implicit")
        fail(who, "tendon_compliance_dynamics_mode must be 'explicit' or 'implicit', found '",
             s.tendonComplianceDynamicsMode, "'");
    explicit_ = s.tendonComplianceDynamicsMode == "explicit";
    width_ = s.optimalFiberLength * std::sin(s.pennationAngleAtOptimal);
}

double DeGroote2016Muscle::activationDerivative(double u, double a) const {
    if (spec_.ignoreActivationDynamics) return 0.0;
    return deGrooteActivationDerivative(u, a, spec_.activationTimeConstant,
                                        spec_.deactivationTimeConstant,
                                        spec_.activationDynamicsSmoothing);
}

// OpenSim's calcMuscleLengthInfoHelper, calcFiberVelocityInfoHelper (zero tendon force rate in
// implicit mode) and calcMuscleDynamicsInfoHelper.
MuscleState DeGroote2016Muscle::evaluate(double a, double lMT, double vMT, bool rigid,
                                         bool explicitMode, double ft) const {
    const MuscleSpec& s = spec_;
    const double fiso = s.maxIsometricForce, ofl = s.optimalFiberLength, tsl = s.tendonSlackLength;
    const double e0 = s.tendonStrainAtOneNormForce;
    const double vmaxMps = s.maxContractionVelocity * ofl;
    MuscleState m;
    m.activation = a;
    m.normTendonLength = rigid ? 1.0 : tendonForceLengthInverse(ft, e0);
    m.tendonLength = tsl * m.normTendonLength;
    m.fiberLengthAlongTendon = lMT - m.tendonLength;
    m.fiberLength =
        std::sqrt(m.fiberLengthAlongTendon * m.fiberLengthAlongTendon + width_ * width_);
    m.normFiberLength = m.fiberLength / ofl;
    const double cosphi = m.fiberLengthAlongTendon / m.fiberLength;
    const double sinphi = width_ / m.fiberLength;
    m.pennationAngle = std::asin(sinphi);
    m.passiveForceMultiplier =
        s.ignorePassiveFiberForce
            ? 0.0
            : passiveForceLength(m.normFiberLength, s.passiveFiberStrainAtOneNormForce);
    m.activeForceLengthMultiplier = activeForceLength(m.normFiberLength, s.activeForceWidthScale);
    if (explicitMode && !rigid) {
        const double normFiberForce = ft / cosphi;
        m.forceVelocityMultiplier =
            (normFiberForce - m.passiveForceMultiplier) / (a * m.activeForceLengthMultiplier);
        m.normFiberVelocity = forceVelocityInverse(m.forceVelocityMultiplier);
        m.fiberVelocity = m.normFiberVelocity * vmaxMps;
        m.fiberVelocityAlongTendon = m.fiberVelocity / cosphi;
        m.tendonVelocity = vMT - m.fiberVelocityAlongTendon;
    } else {
        m.tendonVelocity = 0.0;  // rigid tendon, or implicit mode with zero tendon force rate
        m.fiberVelocityAlongTendon = vMT - m.tendonVelocity;
        m.fiberVelocity = m.fiberVelocityAlongTendon * cosphi;
        m.normFiberVelocity = m.fiberVelocity / vmaxMps;
        m.forceVelocityMultiplier = forceVelocity(m.normFiberVelocity);
    }
    const double tanphi = width_ / m.fiberLengthAlongTendon;
    m.pennationAngularVelocity = -m.fiberVelocity / m.fiberLength * tanphi;
    m.activeFiberForce = fiso * (a * m.activeForceLengthMultiplier * m.forceVelocityMultiplier);
    const double elastic = fiso * m.passiveForceMultiplier;
    m.fiberDampingForce = fiso * s.fiberDamping * m.normFiberVelocity;
    m.passiveFiberForce = elastic + m.fiberDampingForce;
    m.fiberForce = m.activeFiberForce + elastic + m.fiberDampingForce;
    m.fiberForceAlongTendon = m.fiberForce * cosphi;
    if (rigid) {
        m.normTendonForce = m.fiberForce / fiso * cosphi;
        m.tendonForce = m.fiberForceAlongTendon;
    } else {
        m.normTendonForce = ft;
        m.tendonForce = fiso * ft;
    }
    return m;
}

MuscleState DeGroote2016Muscle::state(double a, double lMT, double vMT, double ft) const {
    return evaluate(a, lMT, vMT, spec_.ignoreTendonCompliance, explicit_, ft);
}

double DeGroote2016Muscle::equilibriumResidual(double a, double lMT, double vMT, double ft) const {
    const MuscleState m = evaluate(a, lMT, vMT, false, false, ft);
    return m.normTendonForce - m.fiberForceAlongTendon / spec_.maxIsometricForce;
}

// OpenSim's computeInitialFiberEquilibrium with solveBisection(residual, 0, 5, 1e-10, 100).
EquilibriumResult DeGroote2016Muscle::equilibrium(double a, double lMT, double vMT) const {
    EquilibriumResult r;
    if (spec_.ignoreTendonCompliance) {
        r.status = EquilibriumStatus::RigidTendon;
        r.residual = 0.0;
        r.state = state(a, lMT, vMT, numerics::kNaN);
        return r;
    }
    auto residual = [&](double ft) { return equilibriumResidual(a, lMT, vMT, ft); };
    double left = kMinNormTendonForce, right = kMaxNormTendonForce;
    const double tolerance = 1e-10;
    const int maxIterations = 100;
    if (residual(left) * residual(right) >= 0) {
        r.status = EquilibriumStatus::Failed;
        r.message =
            message("DeGrooteFregly2016Muscle '", spec_.name,
                    "': equilibrium failed: the residual has the same sign at normalized tendon "
                    "forces 0 and 5 (activation ",
                    a, ", MTU length ", lMT, " m)");
        r.state = numerics::nanState();
        return r;
    }
    double midpoint = left;
    double residualLeft = residual(left);
    int iter = 0;
    while (iter < maxIterations && (right - left) > tolerance) {
        midpoint = 0.5 * (left + right);
        const double residualMid = residual(midpoint);
        if (residualMid * residualLeft < 0) {
            right = midpoint;
        } else {
            left = midpoint;
            residualLeft = residual(left);
        }
        ++iter;
    }
    r.status = EquilibriumStatus::Converged;
    r.iterations = iter;
    r.fiberStateValue = midpoint;
    r.residual = residual(midpoint) * spec_.maxIsometricForce;
    r.state = state(a, lMT, vMT, midpoint);
    return r;
}

}  // namespace neuromech
